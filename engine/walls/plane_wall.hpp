#pragma once
// A plane wall: an infinite plane with an imposed velocity. The contact laws
// read it (WallBatch); engine/walls/boundaries.hpp owns the walls of a
// simulation, moves them and sums their reactions.
#include <string>

#include "engine/core/dim.hpp"

namespace demlab {

template <int D>
struct PlaneWall {
  using Vec = typename Dim<D>::Vec;
  Vec point = Vec::Zero();   // a point on the plane [m]
  Vec normal = Vec::UnitX(); // unit normal pointing into the particles' side
  Vec velocity = Vec::Zero();// imposed velocity [m/s]
  Vec force = Vec::Zero();   // reaction: force the particles exert on the wall this step [N]
  double work = 0.0;         // work done by the wall on the particles [J]
  std::string name;
};

}  // namespace demlab
