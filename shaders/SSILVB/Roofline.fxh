// SSILVB/Roofline.fxh: the slice pass's fetch-only twin (_SSILVB_FETCH_ONLY 1), for the bench's roofline: the
// depth fetches of SSILVB/Slices.fxh's march (and, with indirect light, a normal and a colour fetch for every
// sample: an upper bound), none of its math. Not an image: its sum only keeps the fetches alive.
//
// Uses the includer's accessors SSILVB_FetchViewZ, SSILVB_FetchNormal and SSILVB_FetchRadiance.
#ifndef _SSILVB_ROOFLINE_FXH
#define _SSILVB_ROOFLINE_FXH

#include "Settings.fxh"

void SSILVB_FetchOnly(inout float fetched, float2 suv, float lod, float radianceLod)
{
#if _SSILVB_THICKNESS_PASS
    float2 zt = SSILVB_FetchDepthThickness(suv, lod); // what the slice pass's samples read (SSILVB_MakeSample)
    fetched += zt.x + zt.y;
#else
    fetched += SSILVB_FetchViewZ(suv, lod);
#endif
#if SSILVB_FEATURES >= 2
    fetched += SSILVB_FetchNormal(suv).x + SSILVB_FetchRadiance(suv, radianceLod).x;
#endif
}

#endif // _SSILVB_ROOFLINE_FXH
