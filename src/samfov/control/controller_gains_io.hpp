#pragma once
/// @file
/// YAML I/O of ControllerGains (non-real-time; throws samfov::Error naming file and field; an
/// unknown key is an error). Every key is optional and defaults to ControllerGains{}.

#include <string>

#include "samfov/control/controller_gains.hpp"

namespace samfov {

namespace yaml {
struct Node;  // core/yaml_util.hpp; kept out of this header so yaml-cpp stays out of control
}  // namespace yaml

/// Loads a gains file (format: models/controller/default_gains.yaml).
ControllerGains loadControllerGains(const std::string& path);
/// Reads gains from a YAML map (e.g. the `gains:` section of a scenario), starting from `base`.
ControllerGains readControllerGains(const yaml::Node& node,
                                    const ControllerGains& base = ControllerGains{});
/// Writes every field, in the same format (for run folders).
std::string controllerGainsToYaml(const ControllerGains& gains);
/// models/controller/default_gains.yaml of this source tree.
std::string defaultControllerGainsPath();

}  // namespace samfov
