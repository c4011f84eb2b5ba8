// The model and the searcher of examples/downstream, registered into synergy's registries by the
// program (main.cpp) and by the plug-in (plugin.cpp) the stock `synergy` tool loads
// (`synergy --plugin libdownstream_plugin.so replay …`).
#pragma once

namespace downstream {

/// Registers the model "DownstreamRamp" and the searcher "random_local" ([searcher.random_local]).
void register_all();

}  // namespace downstream
