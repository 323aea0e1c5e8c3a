// Pipeline settings from a YAML file of `name: value` pairs (the same file a launch file loads
// with <rosparam file=...>), so the command line and the node share one set per camera.
#pragma once

#include <string>

#include "iropro/perception/tabletop_segmenter.h"

namespace iropro {
namespace perception {

// Applies every pair of `path` to `params`. False, with "file:line: name: message", on a missing
// file, bad YAML, an unknown name or a bad value.
bool loadTabletopParamsFile(const std::string& path, TabletopParams& params, std::string* error);

}  // namespace perception
}  // namespace iropro
