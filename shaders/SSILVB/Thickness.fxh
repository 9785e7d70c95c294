// SSILVB/Thickness.fxh: how thick each depth sample is taken to be (_SSILVB_THICKNESS_MODEL 2, the DepthThickness
// pass). A depth buffer holds front faces only; the bitmask needs the back face too (SSILVB/Bitmask.fxh). The
// growing model, max(Thickness, 0.1 z), takes a pole 5 m away as 0.5 m thick, and the wall behind it is then
// over-occluded, the more the more samples land on the pole: its AO error rose with quality (README, "Depth for
// far samples, and thickness"). Thin objects are thin across the screen too, and that the depth buffer does show:
// here a pixel's thickness is its surface's extent across the screen, where that is less than the cap.
//
// Along 4 lines through the pixel (the axes and the diagonals), each side is walked out in steps growing by half
// until depth falls away behind the surface (by more than the Thickness setting and more than a slope of
// SSILVB_THICKNESS_FALL_SLOPE: one surface at grazing angles, a thin object against a wall behind it); the line's
// width is the view-space distance between its last taps on the surface (adding half of each last step, where the
// edge lies, overshot: a 0.12 pole measured 0.19, and columns' AO rose with quality at 320 x 180). A line that
// finds no fall before the cap's extent (or leaves the screen) says nothing. A line across a thin object is short
// in every direction but along the object; a line along a convex object's rim is short too, but the line across
// the rim is not: so each pair of perpendicular lines says its longer width, and the pixel takes the lower of the
// two pairs.
// A board seen face-on (a seat, a table top seen from above) is wider than the cap, and its extent says the cap;
// but where it ends in a fall its edge shows how thick it is (SSILVB_SideFaceBound, _SSILVB_THICKNESS_SIDES).
// What it cannot see: a board seen edge-on (shelves, a table top at eye level) shows only its edge, and is taken
// as thin as that edge (README, "Thickness from the surface's extent").
//
// The including file provides SSILVB_FetchViewZ(uv, lod) (SSILVB/Slices.fxh's accessor).
#ifndef _SSILVB_THICKNESS_FXH
#define _SSILVB_THICKNESS_FXH

#include "Settings.fxh"
#include "Depth.fxh"

// The growing model (_SSILVB_THICKNESS_MODEL 1) and model 2's cap: from the Thickness setting up, growing with
// distance (GT-VBGI's idea: far objects are big objects).
float SSILVB_GrowingThickness(float thickness, float z)
{
    return max(thickness, _SSILVB_THICKNESS_GROWTH * z);
}

// Model 2's cap: the thickness of surfaces wider than it (walls, floors, solid boxes seen face-on), and how far the
// lines are walked. _SSILVB_BACK_GROWTH, where defined, grows it faster than the growing model's, for back faces
// only: the joins keep the growing model's (SSILVB_VisibilityAdd; an experiment, README, "Thickness from the
// surface's extent").
float SSILVB_BackCap(float thickness, float z)
{
#ifdef _SSILVB_BACK_GROWTH
    return max(thickness, _SSILVB_BACK_GROWTH * z);
#else
    return SSILVB_GrowingThickness(thickness, z);
#endif
}

// A tap is off the surface where depth grows by more than this many times the lateral step (8: about 83 degrees
// from facing the camera; grazing floors and table tops stay one surface, a pole in front of a wall does not).
static const float SSILVB_THICKNESS_FALL_SLOPE = 8.0;
// Taps per side: steps 1, 2, 3, 5, 8, ... 140 pixels.
static const int SSILVB_THICKNESS_TAPS = 12;

// The depth step beyond which a tap is off the surface, over `lateral` view units across the screen.
float SSILVB_FallJump(float thickness, float lateral)
{
    return max(thickness, SSILVB_THICKNESS_FALL_SLOPE * lateral);
}

#if _SSILVB_THICKNESS_SIDES
// A face that ends in a fall has a side face there (a board's edge, a box's side), taken as perpendicular to it. Where
// that side turns towards the camera, it shows on screen beyond the edge for as deep as the object is: the walk's taps
// on it reach `h` into the surface (along -n, from the pixel's plane), and the object is no deeper than h and what
// fits in the gap between the last of them (`last`) and the first tap beyond the fall (gapPx pixels). Returned: that
// depth, h + the gap over the screen speed (pixels per metre along the line) of a point moving from `last` along -n,
// where it moves outwards, along the walk (within acos(_SSILVB_SIDE_ALIGN) of it: across an edge at a slant, the
// side may be one that turns away, as a box's end does); none (a large value) where the side turns away (the back
// of a box seen from the front: it may be as deep as it likes). A curved surface has no edge, but its silhouette
// bounds it loosely: at the top of a pipe of radius R seen from an elevation b, h = R (1 + sin b), which along the
// view ray (SSILVB_SurfaceThickness) is R (1 + sin b) / sin b, at least the diameter.
float SSILVB_SideFaceBound(float3 P, float3 last, float3 n, float2 dir, float gapPx, float2 tanHalfFov,
                           float2 pixelSize)
{
    float h = max(-dot(last - P, n), 0.0);
    // d(x / z) / dt along -n; uv.x = (x / z / tanHalfFov.x + 1) / 2, uv.y = (1 - y / z / tanHalfFov.y) / 2
    float2 speed = (-n.xy + last.xy / last.z * n.z) / last.z;
    float2 px = float2(speed.x / tanHalfFov.x, -speed.y / tanHalfFov.y) * 0.5 / pixelSize;
    float outwards = dot(px, dir) / length(dir);
    return outwards > _SSILVB_SIDE_ALIGN * length(px) ? h + gapPx / outwards : 1e30;
}
#endif

// One side of one line: walks from the pixel (uv, view depth z, view position P) along `dir` (pixels) until depth
// falls away. Returns whether it fell within reachPx; `end` is the last tap on the surface (view space), `off`
// whether the walk left the screen first.
bool SSILVB_SurfaceEnd(float2 uv, float z, float3 P, float2 dir, float reachPx, float focalPx, float2 tanHalfFov,
                       float2 pixelSize, float thickness, float3 n, out float sideBound, out float3 end,
                       out bool off)
{
    sideBound = 1e30;
    float len = length(dir);
    float prevZ = z, prevD = 0.0, d = 1.0;
    bool fell = false, rose = false;
    off = false;
    [loop] for (int i = 0; i < SSILVB_THICKNESS_TAPS && d * len <= reachPx; i++)
    {
        float2 tuv = uv + dir * (d * pixelSize);
        if (any(tuv < 0.0) || any(tuv > 1.0))
        {
            off = true;
            break; // off screen: unknown
        }
        float zt = SSILVB_FetchViewZ(tuv, 0.0);
        float jump = SSILVB_FallJump(thickness, (d - prevD) * len * prevZ / focalPx);
        if (zt - prevZ > jump)
        {
            fell = true;
            break;
        }
#if _SSILVB_THICKNESS_SIDES
        // an object in front (depth rising by a jump) is no side face of this surface: a fall after it says nothing
        // of this surface's depth
        rose = rose || prevZ - zt > jump;
#endif
        prevZ = zt;
        prevD = d;
        d = max(d + 1.0, floor(d * 1.5 + 0.5));
    }
    end = SSILVB_ViewPosition(uv + dir * (prevD * pixelSize), prevZ, tanHalfFov);
#if _SSILVB_THICKNESS_SIDES
    if (fell && !rose)
    {
        // The steps grow: tap the pixels after the last on the surface one by one (a few), for where it falls.
        float3 last = end;
        float lastD = prevD, zPrev = prevZ;
        [loop] for (int k = 0; k < _SSILVB_SIDE_REFINE && lastD + 1.0 < d; k++)
        {
            float2 tuv = uv + dir * ((lastD + 1.0) * pixelSize);
            float zt = SSILVB_FetchViewZ(tuv, 0.0);
            if (zt - zPrev > SSILVB_FallJump(thickness, len * zPrev / focalPx))
            {
                d = lastD + 1.0;
                break;
            }
            lastD += 1.0;
            zPrev = zt;
            last = SSILVB_ViewPosition(tuv, zt, tanHalfFov);
        }
        sideBound = SSILVB_SideFaceBound(P, last, n, dir, (d - lastD - _SSILVB_SIDE_GAP_OFFSET) * len, tanHalfFov,
                                         pixelSize);
    }
#endif
    return fell;
}

// The width of the surface along line `dir` through the pixel, or `cap` where either side finds no fall.
float SSILVB_SurfaceWidth(float2 uv, float z, float3 P, float2 dir, float cap, float focalPx, float2 tanHalfFov,
                          float2 pixelSize, float thickness, float3 n, inout float sideBound)
{
    float reachPx = cap * focalPx / z; // the cap's extent in pixels at the pixel's depth
    float3 endA, endB;
    bool offA, offB;
    float boundA, boundB;
    bool fellA = SSILVB_SurfaceEnd(uv, z, P, dir, reachPx, focalPx, tanHalfFov, pixelSize, thickness, n, boundA,
                                   endA, offA);
    bool fellB = SSILVB_SurfaceEnd(uv, z, P, -dir, reachPx, focalPx, tanHalfFov, pixelSize, thickness, n, boundB,
                                   endB, offB);
    sideBound = min(sideBound, min(boundA, boundB));
#ifdef _SSILVB_THICKNESS_HALF_WIDTH
    // A side that left the screen says nothing: take the other side's half-width twice, where that one fell
    if (fellA != fellB && (offA || offB))
        return min(2.0 * length((fellA ? endA : endB) - P), cap);
#endif
    return fellA && fellB ? min(length(endA - endB), cap) : cap;
}

// The thickness of the surface at pixel uv (view depth z, normal n), at most `cap` (the growing model's) and at
// least a fiftieth of it.
float SSILVB_SurfaceThickness(float2 uv, float z, float3 n, float cap, float focalPx, float2 tanHalfFov,
                              float2 pixelSize, float thickness, out float width)
{
    float sides = 1e30;
    float3 P = SSILVB_ViewPosition(uv, z, tanHalfFov);
    float across = max(SSILVB_SurfaceWidth(uv, z, P, float2(1.0, 0.0), cap, focalPx, tanHalfFov, pixelSize,
                                           thickness, n, sides),
                       SSILVB_SurfaceWidth(uv, z, P, float2(0.0, 1.0), cap, focalPx, tanHalfFov, pixelSize,
                                           thickness, n, sides));
    float diagonal = max(SSILVB_SurfaceWidth(uv, z, P, float2(1.0, 1.0), cap, focalPx, tanHalfFov, pixelSize,
                                             thickness, n, sides),
                         SSILVB_SurfaceWidth(uv, z, P, float2(1.0, -1.0), cap, focalPx, tanHalfFov, pixelSize,
                                             thickness, n, sides));
#if _SSILVB_THICKNESS_SIDES
    // the bound is across the face; the bitmask's back face lies along the view ray (SSILVB/Bitmask.fxh), through a
    // board seen at a grazing angle the longer way
    sides /= max(abs(dot(normalize(P), n)), 1e-3);
#endif
    width = min(across, diagonal);
    return max(min(width, sides), 0.02 * cap);
}

#endif // _SSILVB_THICKNESS_FXH
