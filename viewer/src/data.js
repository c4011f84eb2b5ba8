// The page's data: the JSON document `synergy view` embeds (study/view.hpp), decoded once.
// Positions are float32 (frame, point, xyz) in the trunk frame (x forward, y left, z up, metres);
// three.js is Y up, so the scene shows trunk (x, y, z) at (y, z, x), as the BVH export does.

/** Float32Array from RFC 4648 base64 of little-endian float32 values. */
export function decodeFloats(b64) {
  if (typeof b64 !== 'string' || b64.length === 0) return new Float32Array(0);
  const text = atob(b64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
  return new Float32Array(bytes.buffer, 0, Math.floor(bytes.length / 4));
}

/** Scene coordinates (three.js, Y up) of a trunk-frame point. */
export function toScene(x, y, z) {
  return [y, z, x];
}

/** Trunk-frame coordinates of a scene point (the inverse of toScene). */
export function toTrunk(sx, sy, sz) {
  return [sz, sx, sy];
}

// Drawing order along the arm.
const ROLE_ORDER = ['clavicle', 'shoulder', 'elbow', 'wrist', 'end_effector'];

/** A motion's decoded arrays: positions, roles in arm order, hand speed. */
export function decodeMotion(m) {
  const positions = decodeFloats(m.positions);
  const points = m.roles.length;
  const frames = m.frames;
  if (positions.length !== frames * points * 3)
    throw new Error(`motion '${m.name}': ${positions.length} position values for ${frames} frames of ${points} points`);
  const order = ROLE_ORDER.map((r) => m.roles.indexOf(r)).filter((i) => i >= 0);
  return {
    name: m.name,
    rate: m.rate_hz,
    frames,
    points,
    roles: m.roles,
    order,
    hand: m.roles.indexOf('end_effector'),
    positions,
    speed: m.speed ? decodeFloats(m.speed) : null,
    tags: m.tags || {},
  };
}

/** Trunk-frame position of point p at frame f. */
export function pointAt(motion, f, p) {
  const i = (f * motion.points + p) * 3;
  return [motion.positions[i], motion.positions[i + 1], motion.positions[i + 2]];
}

/** The whole document, decoded: runs with their syntheses, captured motions by id. */
export function loadDocument(text) {
  const doc = JSON.parse(text);
  if (doc.format !== 'synergy-view-1') throw new Error(`unknown page data format '${doc.format}'`);
  const motions = new Map();
  for (const [id, m] of Object.entries(doc.motions)) motions.set(id, decodeMotion(m));
  const runs = doc.runs.map((r) => ({
    ...r,
    syntheses: r.syntheses.map((s) => ({
      ...decodeMotion(s),
      motion: s.motion,
      distance_m: s.distance_m,
      targets: s.targets,
      held_from_frame: s.held_from_frame,
      stop_reason: s.stop_reason,
      frameDistance: s.frame_distance ? decodeFloats(s.frame_distance) : null,
    })),
  }));
  return { title: doc.title, generator: doc.generator, runs, motions };
}
