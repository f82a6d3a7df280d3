#pragma once
// What every lean mold of the EquatorCutSphere must keep, whichever way it was made lean (the
// bounded adaptive contour, the error-bounded decimation): closed, manifold, outward, no
// degenerate faces and no self-intersections, the layout's two pieces, and the cut open by the
// independent probe.

#include <gtest/gtest.h>

#include "planner/check/mesh_check.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace flexcast::testing {

/// Expects `c.lean` closed, manifold, outward, without degenerate faces or self-intersections,
/// in two pieces with MoldGen's check passing and every cut open by probe_cuts.
inline void expect_sound_lean_mold(const RemoldedSphere& c) {
  const MeshCheckResult check = run_mesh_check(c.lean.mold_mm, MeshCheckOptions{});
  EXPECT_TRUE(check.watertight);
  EXPECT_TRUE(check.manifold);
  EXPECT_TRUE(check.consistently_oriented);
  EXPECT_TRUE(check.outward);
  EXPECT_EQ(check.degenerate_faces, 0u);
  EXPECT_EQ(check.self_intersections, 0u);
  EXPECT_TRUE(c.lean.check_failures.empty());
  EXPECT_EQ(c.lean.pieces.size(), 2u);
  const CutProbe probe = probe_cuts(c.lean.mold_mm, c.lean.rotation, c.sphere.mesh, c.sphere.layout,
                                    c.options.shell_thickness_mm);
  EXPECT_GT(probe.stations, 100u);
  EXPECT_EQ(probe.closed_stations, 0u);
}

}  // namespace flexcast::testing
