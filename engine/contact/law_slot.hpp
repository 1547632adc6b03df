#pragma once
// One contact law of a simulation and the contacts it computes: its
// particle–particle and particle–wall lists (pairs in contact order, flat
// history), and the candidates of the last contact search that go to it.
#include <memory>
#include <vector>

#include "engine/contact/contact_list.hpp"
#include "engine/laws/contact_law.hpp"

namespace demlab {

template <int D>
struct LawSlot {
  std::unique_ptr<ContactLaw<D>> law;
  ContactList<Pair> contacts;
  ContactList<WallPair> wall_contacts;
  std::vector<Pair> fresh;           // this law's share of the candidates (several laws only)
  std::vector<WallPair> fresh_walls;
};

}  // namespace demlab
