// GTAO baseline: SSILVB.fx with two horizon angles per slice in place of the visibility bitmask (Jimenez,
// Wu, Pesce, Jarabo, "Practical Realtime Strategies for Accurate Indirect Occlusion", 2016), everything
// else equal: slices, steps, step distribution, noise, radius, denoiser and composite. For the bench.
#define _SSILVB_VISIBILITY 1
#define _SSILVB_TECHNIQUE SSILVB_GTAO
#include "SSILVB.fx"
