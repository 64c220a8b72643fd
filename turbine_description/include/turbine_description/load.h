// The one reader of a turbine's dimensions from a parameter source: every field of the schema
// (fields(), docs/CONTRACTS.md section 2) under `prefix`, each one required. ROS-free: `Src` is any
// source with `bool get(const std::string& key, double*)` and `bool get(const std::string& key,
// int*)`, e.g. param_loader::StrictLoader (a node's `turbine/` parameters, which the launch files
// load from config/turbines/*.yaml or a farm file) or the offline tools' YAML source; a missing
// key, a wrong type or an unknown key is the source's error, naming the key.
//
//   turbine_description::loadDimensions(p, "turbine/", &cfg.turbine);
//   p.check(turbine_description::validate(cfg.turbine));   // the one validator (or the config's)
#pragma once

#include <string>

#include "turbine_description/dimensions.h"

namespace turbine_description {

/// Reads every dimension `prefix + name`; a field whose key failed keeps its value. True when all
/// were read. Consistency is validate()'s job (call it, or a config validator that calls it, once).
template <typename Src>
bool loadDimensions(Src& p, const std::string& prefix, TurbineDimensions* d) {
  bool all = true;
  for (const FieldSpec& f : fields()) {
    const std::string key = prefix + f.name;
    if (f.isInteger()) {
      int v = 0;
      if (p.get(key, &v))
        d->*(f.integer) = v;
      else
        all = false;
    } else {
      double v = 0.0;
      if (p.get(key, &v))
        d->*(f.real) = v;
      else
        all = false;
    }
  }
  return all;
}

}  // namespace turbine_description
