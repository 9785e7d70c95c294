// SSILVB/Denoise.fxh: edge-aware weights for the spatial denoiser and the depth-aware upsample.
// A tap counts when it lies on the same surface: close in view depth relative to the centre's depth, with a
// similar normal. Per-pixel noise (slice rotation, step jitter) then averages out over the kernel.
#ifndef _SSILVB_DENOISE_FXH
#define _SSILVB_DENOISE_FXH

// Relative depth difference at which a tap's weight falls to 1/e, and the normal-agreement exponent.
static const float SSILVB_DENOISE_DEPTH_SIGMA = 0.02;
static const float SSILVB_DENOISE_NORMAL_POWER = 16.0;

float SSILVB_EdgeWeight(float zCenter, float3 nCenter, float zTap, float3 nTap)
{
    float dz = abs(zTap - zCenter) / (zCenter * SSILVB_DENOISE_DEPTH_SIGMA);
    return exp(-dz * dz) * pow(saturate(dot(nCenter, nTap)), SSILVB_DENOISE_NORMAL_POWER);
}

#endif // _SSILVB_DENOISE_FXH
