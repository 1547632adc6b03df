#pragma once
// A clamped group: particles whose velocity is imposed (a loading platen
// made of particles, a clamped layer). Members are fixed and do not rotate;
// the group's force is the contact force the rest exerts on them.
#include <string>
#include <vector>

#include "engine/core/dim.hpp"

namespace demlab {

template <int D>
struct ClampGroup {
  using Vec = typename Dim<D>::Vec;
  std::string name;
  std::vector<int> members;
  Vec velocity = Vec::Zero();  // imposed on every member [m/s]
  Vec force = Vec::Zero();     // contact force the specimen exerts on the group this step [N]
};

}  // namespace demlab
