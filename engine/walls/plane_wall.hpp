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
  double friction = -1.0;    // Coulomb coefficient of its contacts; < 0: the contact law's own μ
  // >= 0: the normal force [N] its contacts push it with, held within each
  // step (engine/walls/held_load.hpp); < 0: none, the wall only moves at its velocity.
  double held_load = -1.0;
  double held_reached = 0.0;  // the load it held on the last step it held one [N]
  std::string name;

  // The Coulomb coefficient a contact law uses against this wall.
  double friction_or(double law_mu) const { return friction < 0.0 ? law_mu : friction; }
};

}  // namespace demlab
