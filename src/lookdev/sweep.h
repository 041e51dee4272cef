// Lookdev sweeps (issue #10): one material rendered once per value of one MTL statement.
//   Ns=10,50,200,1000            a scalar (values split on ',')
//   Kd=0.8,0.2,0.2;0.2,0.8,0.2   a colour (Ka, Kd, Ks, Ke, Tf: values split on ';', the
//                                components of one value on ',')
//   illum=2,3,5                  the illumination model
//   map_Kd.-s=1,2,4              a texture option of a map the material has (values split on
//                                ',' unless a ';' is present, for options of several numbers)
// Any other keyword the MTL parser uses works as a scalar; a ';' anywhere makes ';' the
// separator. One it keeps without using (unknown, or ignored as map_ao) is refused by
// planCells (app/lookdev_session.cpp): its cells would not differ.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace illum {

struct SweepAxis {
  std::string key;                  // MTL keyword as written: "Ns", "Kd", "map_Kd"
  std::string option;               // texture option ("-s"), empty for a statement
  std::vector<std::string> values;  // each as written ("0.8,0.2,0.2")

  std::string name() const { return option.empty() ? key : key + "." + option; }
  // The statement (and option) it sets, in one spelling whatever the case or alias
  // ("map_Bump.-bm" and "bump.-bm" are one): two axes of one statement would overwrite.
  std::string statement() const;
  // "Ns=200", "Kd=0.8,0.2,0.2", "map_Kd.-s=2".
  std::string label(size_t i) const { return name() + "=" + values[i]; }
};

// Parses KEY=V1,V2,... into `axis`. Returns "" or what is wrong with the spec.
std::string parseSweep(std::string_view spec, SweepAxis& axis);

// Sets `result` to the material block (its lines, newmtl first) with value `i` of `axis`
// applied, every other line where it was: the statement's first line becomes "KEY value" (and
// its later ones blank), or "KEY value" is added after the block; a texture option is appended
// to the map's line (later options win). `line`, if given, is set to the swept value's line
// in the block (1-based). Returns "" or why not (the material has no such map).
std::string applySweep(const std::string& block, const SweepAxis& axis, size_t i,
                       std::string& result, int* line = nullptr);

}  // namespace illum
