// The viewer page's script and style: viewer/src (three.js, uPlot and quadforce's own modules)
// bundled by esbuild at build time (viewer/build.mjs writes the definitions).
#pragma once

#include <string_view>

namespace quadforce::view {

/// The page's JavaScript (an IIFE, ASCII, with the bundled packages' license texts first).
std::string_view viewer_script();
/// The page's CSS (ASCII).
std::string_view viewer_style();

}  // namespace quadforce::view
