// HBIL baseline: SSILVB.fx with horizon-based indirect lighting in place of the visibility bitmask (B.
// Mayaux, "Horizon-Based Indirect Lighting", 2018: light fills the arc between successive horizons),
// everything else equal: slices, steps, step distribution, noise, radius, denoiser and composite.
#define _SSILVB_VISIBILITY 2
#define _SSILVB_TECHNIQUE SSILVB_HBIL
#include "SSILVB.fx"
