// The arguments of entry points that no options struct holds (worker threads, a motion limit, a
// progress interval, a chain's DoF count, a seed), described as options are (core/options.hpp), and
// the one check of a value against any description: the command line's flags, Python's keyword
// arguments and docs/options.md take their types and ranges from here and from the [fit] settings.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <synergy/core/options.hpp>
#include <synergy/core/types.hpp>

namespace synergy {

/// What a call takes besides its options structs; the defaults are the entry points' defaults.
struct RunArguments {
  int threads = 0;
  std::int64_t limit = 0;
  double progress_interval = 0.5;
  int dofs = 7;
  std::int64_t seed = 1;
};

template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, RunArguments>
void describe_options(V& v, O& a) {
  v.integer(a.threads, {"threads", "", "worker threads (0: all cores)", Range::closed(0, 1024), false});
  v.integer(a.limit, {"limit", "motions", "the first N motions of every source (0: all; a study source's `limit`)", Range::closed(0, 1e6), false});
  v.real(a.progress_interval,
         {"progress_interval", "s", "seconds between progress reports", Range::open_closed(0, 86400), false});
  v.integer(a.dofs, {"dofs", "", "revolute DoFs of a chain (the synthesis arm has 7)",
                     Range::closed(1, kMaxDofs), false});
  v.integer(a.seed, {"seed", "", "a seed, one value of the seeds axis (run id …sSEED; [sweep] seeds); `--seeds`: a non-empty list of them",
                     Range::closed(0, 9e18), false});
}

/// The description named `name` in `specs`, or nullptr.
const OptionSpec* find_option_spec(const std::vector<OptionSpec>& specs, std::string_view name);
/// The description of RunArguments field `name`; throws InternalError when there is none.
const OptionSpec& argument_spec(std::string_view name);

/// Checks `text` (a command-line value) against `spec`: an integer field takes a decimal integer
/// (no fraction, no exponent, a negative value refused before any conversion), a number field a
/// finite number, each within the range. Empty when it is valid, else "WHAT: TEXT: problem" (as invalid_value writes it).
std::string check_argument_text(const OptionSpec& spec, std::string_view text, std::string_view what);
/// The same for a number (a Python argument): an integer field refuses a value with a fraction.
std::string check_argument_value(const OptionSpec& spec, double value, std::string_view what);

/// Throws InputError ("dofs: N: must be in [1, 24]") unless 1 ≤ n ≤ kMaxDofs: every function that
/// sizes parameters by a DoF count checks this before it allocates.
void check_dof_count(int n);

}  // namespace synergy
