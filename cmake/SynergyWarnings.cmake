# synergy_target_warnings(target): the project's warning set, errors when SYNERGY_WERROR is on.
# Third-party headers come in as SYSTEM includes (imported targets), so they never trip these.
function(synergy_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast
                                           -Woverloaded-virtual
                                           # GCC 12 false positives on std::string concatenation (GCC PR105329).
                                           -Wno-restrict)
  if(SYNERGY_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
