// examples/downstream's model and searcher as a plug-in of the stock tool, so the runs
// downstream_sweep writes replay, report and view with an installed `synergy`:
//   synergy --plugin build-downstream/libdownstream_plugin.so replay out/downstream.h5 RUN
// It links no synergy library (synergy::plugin): the tool provides synergy's code.
#include <synergy/core/plugin.hpp>

#include "downstream_models.hpp"

SYNERGY_PLUGIN("downstream") { downstream::register_all(); }
