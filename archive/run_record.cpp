#include <synergy/archive/run_record.hpp>

#include <synergy/archive/integrity.hpp>

#include <synergy/core/errors.hpp>
#include <synergy/core/validation.hpp>

#include <cctype>
#include <cmath>
#include <stdexcept>

namespace synergy::archive {

std::string_view run_status_name(RunStatus status) { return status == RunStatus::Ok ? "ok" : "failed"; }

std::string_view run_role_name(RunRole role) {
  switch (role) {
    case RunRole::Fit: return "fit";
    case RunRole::Fold: return "fold";
    case RunRole::Transfer: return "transfer";
  }
  return "fit";
}

std::optional<RunRole> parse_run_role(std::string_view name) {
  for (const RunRole r : {RunRole::Fit, RunRole::Fold, RunRole::Transfer})
    if (name == run_role_name(r)) return r;
  return std::nullopt;
}

ChainRecord chain_record(const Chain& chain) {
  ChainRecord r;
  r.name = chain.name();
  for (int j = 0; j < chain.num_joints(); ++j) {
    const Joint& joint = chain.joint(j);
    r.joint_names.push_back(joint.name);
    r.joint_roles.emplace_back(role_name(joint.role));
    r.joint_offsets.push_back(joint.offset);
    for (const Dof& d : joint.dofs) {
      r.dof_joint.push_back(j);
      r.dof_names.push_back(d.name);
      r.dof_axes.push_back(d.axis);
      r.dof_lower.push_back(d.lower);
      r.dof_upper.push_back(d.upper);
    }
  }
  r.end_offset = chain.end_offset();
  r.text = format_chain(chain);
  return r;
}

Chain rebuild_chain(const ChainRecord& r) {
  const size_t joints = r.joint_names.size();
  const size_t dofs = r.dof_names.size();
  if (r.joint_roles.size() != joints || r.joint_offsets.size() != joints)
    throw InputError("chain '" + r.name + "': joint arrays differ in length");
  if (r.dof_joint.size() != dofs || r.dof_axes.size() != dofs || r.dof_lower.size() != dofs ||
      r.dof_upper.size() != dofs)
    throw InputError("chain '" + r.name + "': DoF arrays differ in length");
  std::vector<Joint> js(joints);
  for (size_t j = 0; j < joints; ++j) {
    js[j].name = r.joint_names[j];
    const auto role = parse_role(r.joint_roles[j]);
    if (!role) throw InputError("chain '" + r.name + "': unknown role '" + r.joint_roles[j] + "'");
    js[j].role = *role;
    js[j].offset = r.joint_offsets[j];
  }
  std::int64_t previous = 0;
  for (size_t k = 0; k < dofs; ++k) {
    const std::int64_t j = r.dof_joint[k];
    if (j < previous || j >= static_cast<std::int64_t>(joints))
      throw InputError("chain '" + r.name + "': DoF " + std::to_string(k + 1) + " names joint " +
                                  std::to_string(j) + " (joints must be in order, 0.." + std::to_string(joints) + ")");
    previous = j;
    js[static_cast<size_t>(j)].dofs.push_back({r.dof_names[k], r.dof_axes[k], r.dof_lower[k], r.dof_upper[k]});
  }
  return Chain(r.name, std::move(js), r.end_offset);
}

std::vector<std::string> split_ids(const std::string& list) {
  std::vector<std::string> out;
  if (list.empty()) return out;
  std::string::size_type at = 0;
  for (;;) {
    const auto comma = list.find(',', at);
    out.push_back(list.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (comma == std::string::npos) return out;
    at = comma + 1;
  }
}

std::string validate_id(const std::string& id) {
  if (id.empty()) return "id is empty";
  if (id.size() > 200) return "id '" + id.substr(0, 40) + "…' is longer than 200 characters";
  if (id.front() == '.') return "id '" + id + "' must not start with '.'";
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-' || c == '+';
    if (!ok) return "id '" + id + "' has '" + std::string(1, c) + "' (allowed: letters, digits, . _ - +)";
  }
  return {};
}

std::string sanitize_id(std::string text) {
  for (char& c : text)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-' && c != '+') c = '_';
  return text;
}

std::string validate(const RunRecord& run) {
  if (std::string e = validate_id(run.run_id); !e.empty()) return "run_id: " + e;
  const std::string where = "run '" + run.run_id + "': ";
  const auto p = static_cast<size_t>(run.best_parameters.size());
  if (run.parameter_names.size() != p && !run.parameter_names.empty())
    return where + "parameter_names has " + std::to_string(run.parameter_names.size()) + " entries, best_parameters " +
           std::to_string(p);
  if ((run.parameter_lower.size() != 0 && static_cast<size_t>(run.parameter_lower.size()) != p) ||
      (run.parameter_upper.size() != 0 && static_cast<size_t>(run.parameter_upper.size()) != p))
    return where + "parameter bounds and best_parameters differ in length";
  static const char* fixed[] = {"model",  "ik",   "searcher",   "training_set", "seed",
                                "role",   "scheme", "fold", "source_run",   "sources", "weights"};
  for (const auto& [key, value] : run.cell.extra) {
    if (std::string e = validate_id(key); !e.empty()) return where + "cell key: " + e;
    for (const char* f : fixed)
      if (key == f) return where + "cell key '" + key + "' clashes with the fixed coordinate of that name";
  }
  if (run.cell.transfer.sources.size() != run.cell.transfer.weights.size())
    return where + "cell: " + std::to_string(run.cell.transfer.sources.size()) + " transfer sources but " +
           std::to_string(run.cell.transfer.weights.size()) + " weights";
  if (const std::string e = run.ik_options.validate(); !e.empty()) return where + "ik_options: " + e;
  if (run.evaluation != "scalar" && run.evaluation != "batched")
    return where + "evaluation '" + run.evaluation + "': must be scalar or batched";
  if (run.evaluation == "batched" && (run.simd_isa.empty() || run.batch_lanes < 1 || run.batch_lanes > 64))
    return where + "a batched run needs its instruction set and 1..64 lanes (simd_isa '" + run.simd_isa +
           "', batch_lanes " + std::to_string(run.batch_lanes) + ")";
  if (!std::isfinite(run.speed_weight) || run.speed_weight < 0)
    return where + "speed_weight_s " + exact_number(run.speed_weight) + ": must be finite and >= 0";
  for (const std::string& id : split_ids(run.warm_start))
    if (std::string e = validate_id(id); !e.empty()) return where + "warm_start: " + e;
  if (!run.fingerprint.empty() && !valid_fingerprint(run.fingerprint.text()))
    return where + "fingerprint: two SHA-256 digests (64 lowercase hex digits each) expected";
  if (const std::string e = run.controller.validate(); !e.empty()) return where + "controller: " + e;
  for (size_t i = 0; i < run.syntheses.size(); ++i) {
    const SynthesisRecord& s = run.syntheses[i];
    const std::string sw = where + "synthesis " + std::to_string(i) + ": ";
    if (std::string e = validate_id(s.motion_id); !e.empty()) return sw + "motion_id: " + e;
    if (const std::string e = s.task.validate(); !e.empty()) return sw + e;
    if (static_cast<size_t>(s.theta0.size()) != s.chain.dof_names.size())
      return sw + "theta0 has " + std::to_string(s.theta0.size()) + " angles, the chain " +
             std::to_string(s.chain.dof_names.size()) + " DoFs";
    if (s.frames < 0) return sw + "frames " + std::to_string(s.frames) + " is negative";
    if (!(std::isfinite(s.rate_hz) && s.rate_hz > 0.0 && s.rate_hz <= 10000.0))
      return sw + "rate_hz " + std::to_string(s.rate_hz) + " is outside (0, 10000]";
    if (s.motion.frames() > 0) {
      if (const std::string e = s.motion.validate(); !e.empty()) return sw + "motion: " + e;
      if (s.motion.rate_hz != s.rate_hz)
        return sw + "the motion's rate " + std::to_string(s.motion.rate_hz) + " Hz is not the synthesis rate " +
               std::to_string(s.rate_hz) + " Hz";
    }
  }
  return {};
}

Fingerprint Fingerprint::parse(const std::string& text) {
  if (!valid_fingerprint(text)) return {};
  return {text.substr(0, 64), text.substr(65)};
}

}  // namespace synergy::archive
