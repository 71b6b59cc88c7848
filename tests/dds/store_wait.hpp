#pragma once
// Waiting for a server's keyframe store to hold a run's keyframes (the DDS tests of delivery).
#include <string>

#include "node_fixture.hpp"
#include "slict/mapping/keyframe_store.hpp"

namespace slict::test {

/// The store holds as many keyframes as the listener saw made (a count, cheap to poll). The tests wait on the
/// store, not on the acknowledgements the listener heard: a restarted or thawed server may acknowledge before it
/// and the listener have found each other again (volatile), and only the odometry has to hear every
/// acknowledgement (had it missed one, it would re-send that keyframe); its summary says whether it did.
bool stored_all_made(const std::string& store, const Listener& listener) {
  const size_t made = listener.keyframe_ids().size();
  const auto stored = mapping::stored_keyframe_count(store);
  return made > 0 && stored.ok() && *stored >= made;
}

}  // namespace slict::test
