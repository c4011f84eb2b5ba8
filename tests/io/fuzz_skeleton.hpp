// The ASF skeleton the AMC fuzzer (fuzz/fuzz_amc.cpp) parses its inputs against; the regression
// test replays the kept AMC inputs against the same skeleton.
#pragma once

namespace synergy::testing {

inline constexpr const char* kFuzzAsf =
    ":units\n  length 0.45\n  angle deg\n"
    ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n    name upper\n    direction 0 -1 0\n    length 10\n    axis 0 0 90 XYZ\n    dof rx ry rz\n  end\n"
    "  begin\n    name lower\n    direction 0 -1 0\n    length 5\n    axis 0 0 0 XYZ\n    dof rx\n  end\n"
    ":hierarchy\n  begin\n    root upper\n    upper lower\n  end\n";

}  // namespace synergy::testing
