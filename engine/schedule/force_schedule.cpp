#include "engine/schedule/force_schedule.hpp"

#include <algorithm>

#include "engine/schedule/blocks.hpp"

namespace demlab {

// What each particle adds to its force after the contact pass, in the order
// of one serial pass: first its contributions through slots, when the
// contact blocks are shared (`gather`): those from any block after the first
// block touching the particle, blocks numbered across the laws in contact
// order as contact_pass runs them; then the results of its wall contacts, in
// contact order.
template <int D>
void ForceSchedule<D>::build_index(const std::vector<LawSlot<D>>& laws, int n, bool gather, int contacts,
                                   int wall_contacts) {
  late_start_.assign(n + 1, 0);
  slot_late_.assign(gather ? contacts : 0, 0);
  int slots = 0;
  if (gather) {
    first_block_.assign(n, -1);
    const int particle_blocks = blocks_of(n);
    for (size_t k = 0; k < laws.size(); ++k) {
      const std::vector<Pair>& pairs = laws[k].contacts.pairs;
      for (size_t c = 0; c < pairs.size(); ++c) {
        const int block = contact_block(static_cast<int>(k), pairs[c].i, particle_blocks);
        int which = 0;
        for (int role = 0; role < 2; ++role) {
          const int q = role == 0 ? pairs[c].i : pairs[c].j;
          if (first_block_[q] < 0) first_block_[q] = block;
          if (first_block_[q] != block) {
            which |= 1 << role;
            ++late_start_[q + 1];
          }
        }
        if (which) slot_late_[slot_offset_[k] + c] = 4 * (++slots) + which;
      }
    }
  }
  for (const LawSlot<D>& s : laws)
    for (const WallPair& w : s.wall_contacts.pairs) ++late_start_[w.i + 1];
  for (int i = 0; i < n; ++i) late_start_[i + 1] += late_start_[i];
  late_entry_.resize(late_start_[n]);
  std::vector<int> next(late_start_.begin(), late_start_.end() - 1);  // at rebuilds only
  // The slots, then the walls, each in contact order: so are each particle's entries.
  if (gather) {
    for (size_t k = 0; k < laws.size(); ++k) {
      const std::vector<Pair>& pairs = laws[k].contacts.pairs;
      for (size_t c = 0; c < pairs.size(); ++c) {
        const int late = slot_late_[slot_offset_[k] + c];
        const int slot = (late >> 2) - 1;
        if (late & 1) late_entry_[next[pairs[c].i]++] = 2 * slot;
        if (late & 2) late_entry_[next[pairs[c].j]++] = 2 * slot + 1;
      }
    }
  }
  for (size_t k = 0; k < laws.size(); ++k) {
    const std::vector<WallPair>& pairs = laws[k].wall_contacts.pairs;
    for (size_t c = 0; c < pairs.size(); ++c) late_entry_[next[pairs[c].i]++] = ~(wall_offset_[k] + static_cast<int>(c));
  }
  slot_f_.resize(slots);
  slot_t_.resize(2 * static_cast<size_t>(slots));
  // The lists change only where this index goes stale: their blocks too.
  plan_jobs(laws, blocks_of(n));
  index_gather_ = gather;
  index_contacts_ = contacts;
  index_walls_ = wall_contacts;
  stale_ = false;
}

// The contact pass's blocks follow the particle blocks: block (k, b) holds
// law k's contacts whose first particle (i) lies in particle block b, and
// law k's wall contacts of those particles. So the thread that integrates a
// particle block also computes, in the next pass, the contacts that start
// from it, and the particles' data stays in that core's cache. (With blocks
// of a fixed number of contacts, a settling bed whose few contacts made one
// block had that block computed by the first thread while the second
// integrated half the particles: their data went between the cores twice a
// step, and the integration on 2 threads took as long as on one.) Blocks are
// numbered law by law, then by particle block: in contact order.
template <int D>
int ForceSchedule<D>::contact_block(int law, int i, int particle_blocks) {
  return law * particle_blocks + i / kParticleBlock;
}

template <int D>
void ForceSchedule<D>::plan_jobs(const std::vector<LawSlot<D>>& laws, int particle_blocks) {
  jobs_.clear();
  // In contact order: the one-thread scatter runs them in this order. With
  // one law (the usual case) the pool's shares of the jobs are then the
  // shares of the particle passes.
  for (size_t k = 0; k < laws.size(); ++k) {
    for (int b = 0; b < particle_blocks; ++b) {
      const int first = b * kParticleBlock, last = first + kParticleBlock;
      const std::vector<Pair>& pairs = laws[k].contacts.pairs;
      const std::vector<WallPair>& walls = laws[k].wall_contacts.pairs;
      const ContactJob job{static_cast<int>(k),
                           contact_block(static_cast<int>(k), first, particle_blocks),
                           static_cast<int>(first_row(pairs, first)),
                           static_cast<int>(first_row(pairs, last)),
                           static_cast<int>(first_row(walls, first)),
                           static_cast<int>(first_row(walls, last))};
      if (job.begin < job.end || job.wall_begin < job.wall_end) jobs_.push_back(job);
    }
  }
}

template <int D>
void ForceSchedule<D>::contact_pass(std::vector<LawSlot<D>>& laws, ParticleStore<D>& p, const PlaneWall<D>* walls,
                                    double dt, ThreadPool* pool, LawTally& tally, bool instant) {
  int contacts = 0, wall_contacts = 0;
  slot_offset_.resize(laws.size());
  wall_offset_.resize(laws.size());
  for (size_t k = 0; k < laws.size(); ++k) {
    slot_offset_[k] = contacts;
    contacts += laws[k].contacts.size();
    wall_offset_[k] = wall_contacts;
    wall_contacts += laws[k].wall_contacts.size();
  }
  const int particle_blocks = blocks_of(p.size());
  // A specimen of one particle block runs every pass inline (for_each_block),
  // and its contacts make one block: the plain scatter, which gives the same bits.
  const bool gather = pool != nullptr && particle_blocks > 1;
  if (stale_ || gather != index_gather_ || static_cast<int>(late_start_.size()) != p.size() + 1 ||
      index_contacts_ != contacts || index_walls_ != wall_contacts)
    build_index(laws, p.size(), gather, contacts, wall_contacts);
  for_each_block(pool, particle_blocks, [&](int blk) {
    const int begin = blk * kParticleBlock, end = std::min(p.size(), begin + kParticleBlock);
    std::fill(p.f.begin() + begin, p.f.begin() + end, Vec::Zero());
    std::fill(p.t.begin() + begin, p.t.begin() + end, Dim<D>::ang_zero());
  });
  block_tally_.assign(laws.size() * particle_blocks, LawTally{});
  if (job_breaks_.size() < jobs_.size()) job_breaks_.resize(jobs_.size());
  for (auto& list : job_breaks_) list.clear();
  wall_out_.resize(wall_contacts);
  // The wall contacts only read the state; their results are added after
  // the particle contacts' (build_index).
  const ForceSink<D> sink{p.f.data(), p.t.data()};
  auto run_job = [&](int job) {
    const ContactJob& c = jobs_[job];
    LawSlot<D>& s = laws[c.law];
    if (c.begin < c.end) {
      ContactSlots<D> out;
      if (gather) {
        out.late = slot_late_.data() + slot_offset_[c.law];
        out.f = slot_f_.data();
        out.t = slot_t_.data();
      }
      ContactBatch<D> b{&p, s.contacts.pairs.data(), s.contacts.history.data(), c.begin, c.end, dt, sink,
                        &block_tally_[c.tally], out, instant, &job_breaks_[job]};
      s.law->compute(b);
    }
    if (c.wall_begin < c.wall_end) {
      WallBatch<D> b{&p, walls, s.wall_contacts.pairs.data(), s.wall_contacts.history.data(),
                     c.wall_begin, c.wall_end, dt, wall_out_.data() + wall_offset_[c.law], instant};
      s.law->compute_walls(b);
    }
  };
  if (gather) {
    for_each_block(pool, static_cast<int>(jobs_.size()), run_job);
  } else {  // the plain scatter, on one thread, in contact order
    for (int job = 0; job < static_cast<int>(jobs_.size()); ++job) run_job(job);
  }
  for (const LawTally& t : block_tally_) tally += t;
  // Jobs are in contact order, so this is the order of one serial pass.
  breaks_.clear();
  for (size_t job = 0; job < jobs_.size(); ++job)
    for (const ContactBreak& b : job_breaks_[job]) breaks_.push_back({jobs_[job].law, b});
}

template <int D>
void ForceSchedule<D>::sum_wall_results(const std::vector<LawSlot<D>>& laws, const std::vector<PlaneWall<D>>& walls,
                                        double dt, Vec* wall_force, double* wall_work, LawTally& tally,
                                        bool instant) const {
  for (size_t k = 0; k < laws.size(); ++k) {
    const ContactList<WallPair>& list = laws[k].wall_contacts;
    const WallContactResult<D>* out = wall_out_.data() + wall_offset_[k];
    for (int c = 0; c < list.size(); ++c) {
      const WallContactResult<D>& o = out[c];
      if (!o.active) continue;
      const int w = list.pairs[c].wall;
      wall_force[w] -= o.f;
      wall_work[w] += o.f.dot(walls[w].velocity) * dt;
      tally.friction_work += o.friction_work;
      tally.damping_work += o.damping_work;
      if (instant) {
        tally.elastic_energy += o.elastic_energy;
        tally.force_sum += o.force_norm;
      }
      ++tally.active;
    }
  }
}

template class ForceSchedule<2>;
template class ForceSchedule<3>;

}  // namespace demlab
