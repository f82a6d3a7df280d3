#pragma once
// What a mold mesh must be (closed, manifold, outward, no degenerate faces, no self-intersections),
// and what every lean mold of the EquatorCutSphere must keep besides, whichever way it was made
// lean (the bounded adaptive contour, the error-bounded decimation): the layout's two pieces and
// the cut open by the independent probe.

#include <gtest/gtest.h>

#include "planner/check/mesh_check.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace flexcast::testing {

/// Expects `mold_mm` closed, manifold, consistently oriented outward, without degenerate faces or
/// self-intersections; returns the whole check for the caller's own expectations.
inline MeshCheckResult expect_sound_mold_mesh(const IndexedMesh& mold_mm) {
  const MeshCheckResult check = run_mesh_check(mold_mm, MeshCheckOptions{});
  EXPECT_TRUE(check.watertight);
  EXPECT_TRUE(check.manifold);
  EXPECT_TRUE(check.consistently_oriented);
  EXPECT_TRUE(check.outward);
  EXPECT_EQ(check.degenerate_faces, 0u);
  EXPECT_EQ(check.self_intersections, 0u);
  return check;
}

/// Expects `c.lean` a sound mold mesh in two pieces, MoldGen's check passing and every cut open
/// by probe_cuts.
inline void expect_sound_lean_mold(const RemoldedSphere& c) {
  expect_sound_mold_mesh(c.lean.mold_mm);
  EXPECT_TRUE(c.lean.check_failures.empty());
  EXPECT_EQ(c.lean.pieces.size(), 2u);
  const CutProbe probe = probe_cuts(c.lean.mold_mm, c.lean.rotation, c.sphere.mesh, c.sphere.layout,
                                    c.options.shell_thickness_mm);
  EXPECT_GT(probe.stations, 100u);
  EXPECT_EQ(probe.closed_stations, 0u);
}

}  // namespace flexcast::testing
