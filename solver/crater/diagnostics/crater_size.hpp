// The crater's size from the azimuthal height-change profile (PHYSICS.md, "What is measured").
// Two families: the first definitions (D_c, D_0), kept as they were so that old results keep
// their meaning, and the stated rules of the validation report (issue 26): a rim searched only
// near the crater, and a profile referenced to the far-field final surface, so that a bed whose
// whole surface sinks during the impact still shows its crater.
#pragma once

#include "crater/state/run_result.hpp"

namespace crater {

// The rules' constants, in one place so that docs/engine.md and the tests quote the same numbers.
struct CraterSizeRule {
  // The rim's crest is searched from the zero crossing r_0 outwards, no farther than this many
  // r_0 from the axis (a crater's rim lies just outside its zero crossing; beyond it the profile
  // is ejecta, noise and the wall) ...
  static constexpr double kRimSearchZeroRadii = 2.0;
  // ... and no farther than this fraction of the container radius.
  static constexpr double kRimSearchContainerFraction = 0.8;
  // The far-field reference: the mean height change over rings between these fractions of the
  // container radius (within the height map's radius), each ring weighted by its area.
  static constexpr double kReferenceInner = 0.7;
  static constexpr double kReferenceOuter = 0.9;
};

// D_c (rim-to-rim: twice the radius of the crest of the profile outside the zero crossing, placed
// between rings by a parabola through the highest ring and its neighbours, searched out to
// max_radius) and D_0 (twice the radius where the height change first crosses zero outwards).
// Both 0 when the profile never crosses zero.
void crater_diameters(const CraterProfile& profile, double max_radius, ImpactObservables& out);

// The stated rules: D_c with the bounded rim search, the surface's settlement (far-field
// reference) and D_0 and the bounded D_c of the profile minus that settlement. Each 0 when there
// is no crossing; the settlement is 0 when no ring lies in the reference band.
void bounded_crater_diameters(const CraterProfile& profile, double container_radius,
                              ImpactObservables& out);

}  // namespace crater
