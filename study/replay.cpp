#include <synergy/study/replay.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <synergy/core/controller.hpp>
#include <synergy/core/distance.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/core/tabulated_model.hpp>

namespace synergy::study {

Motion resynthesize(const archive::RunRecord& run, std::size_t index, SynthesisSummary* summary) {
  if (index >= run.syntheses.size())
    throw InputError("run '" + run.run_id + "' has " + std::to_string(run.syntheses.size()) +
                                " syntheses, no index " + std::to_string(index));
  const archive::SynthesisRecord& s = run.syntheses[index];
  const Chain chain = archive::rebuild_chain(s.chain);
  const int n = chain.num_dofs();
  // A run of a model computed by callbacks (a Python model) replays from the tables it stored
  // when that model is not registered in this process.
  std::unique_ptr<SynergyModel> model;
  if (s.model_tables && !model_registered(run.model))
    model = std::make_unique<TabulatedModel>(run.model, n, *s.model_tables, run.parameter_names, run.parameter_lower,
                                             run.parameter_upper);
  else
    model = make_synergy_model(run.model);
  auto optimiser = make_ik_optimiser(run.ik, run.ik_options);
  if (s.theta0.size() != n)
    throw InputError("run '" + run.run_id + "': theta0 has " + std::to_string(s.theta0.size()) +
                                " angles, the chain " + std::to_string(n) + " DoFs");
  const VectorQ theta0 = s.theta0;
  const Params& p = run.best_parameters;
  ControllerOptions options = run.controller;
  options.rate_hz = s.rate_hz;  // each synthesis at its own rate (docs/archive.md)
  return s.frames > 0 ? synthesize_frames(chain, theta0, s.task, *optimiser, *model, p, options, s.frames, summary)
                      : synthesize(chain, theta0, s.task, *optimiser, *model, p, options, summary);
}

ReplayResult replay_run(const archive::RunRecord& run, const CapturedLookup& captured) {
  ReplayResult result;
  result.run_id = run.run_id;
  for (std::size_t i = 0; i < run.syntheses.size(); ++i) {
    const archive::SynthesisRecord& s = run.syntheses[i];
    SynthesisSummary summary;
    const Motion m = resynthesize(run, i, &summary);
    SynthesisReplay r;
    r.motion_id = s.motion_id;
    r.frames = m.frames();
    r.stored_frames = s.motion.frames();
    r.stop_reason = std::string(stop_reason_name(summary.stop));
    r.stored_distance = s.distance;
    const bool same_shape = r.frames == r.stored_frames && m.roles == s.motion.roles;
    if (!same_shape) {
      r.max_position_diff = std::numeric_limits<double>::infinity();
      r.max_angle_diff = std::numeric_limits<double>::infinity();
    } else {
      r.max_position_diff = r.frames > 0 ? (m.positions - s.motion.positions).cwiseAbs().maxCoeff() : 0.0;
      r.bit_identical =
          m.positions.size() == 0 ||
          std::equal(m.positions.data(), m.positions.data() + m.positions.size(), s.motion.positions.data());
      if (s.motion.angles.size() > 0) {
        if (s.motion.angles.rows() != m.angles.rows() || s.motion.angles.cols() != m.angles.cols()) {
          r.max_angle_diff = std::numeric_limits<double>::infinity();
          r.bit_identical = false;
        } else {
          r.max_angle_diff = (m.angles - s.motion.angles).cwiseAbs().maxCoeff();
          r.bit_identical =
              r.bit_identical && std::equal(m.angles.data(), m.angles.data() + m.angles.size(), s.motion.angles.data());
        }
      }
    }
    if (captured)
      if (const Motion* c = captured(s.motion_id)) r.distance = distance(m, *c);
    result.max_position_diff = std::max(result.max_position_diff, r.max_position_diff);
    result.max_angle_diff = std::max(result.max_angle_diff, r.max_angle_diff);
    result.bit_identical = result.bit_identical && r.bit_identical;
    result.syntheses.push_back(std::move(r));
  }
  return result;
}

}  // namespace synergy::study
