// SSILVB/Settings.fxh: every compile-time setting of SSILVB, with its default, in one place. ReShade lists
// the user-facing ones under "Preprocessor definitions"; the others (named _SSILVB_*) exist for the harness's
// measurements.
// Every SSILVB header includes this one first, so a header never relies on what its includer defined.
//
// SSILVB_VERSION numbers the effect and its headers together: SSILVB.fx refuses headers of another release.
//
// Version history
//   1  first release (each header carried its own version).
//   2  one settings header; the slice pass split into a shared march and one header per visibility
//      representation; the settled variants (sector distribution, rounding, back face, connection) retired.
//   3  the visibility interface begins each side and is told of every sample (SSILVB_VisibilityBeginSide,
//      SSILVB_VisibilityNext); the ambient accessors work per slice (SSILVB_AmbientBegin, SSILVB_AmbientAlong,
//      SSILVB_AmbientConstant); a sector is taken when a twentieth of it is covered (_SSILVB_SECTOR_COVER).
//   4  directions between the view vector and the projected normal take their own slice angle, in both
//      representations (samples carry dot(w, V): SSILVB_Sample.cosV); during a slice's march the pixel's normal is
//      over the slice's projLen and V is made from P (SSILVB_Pixel.invLen).
//   5  indirect light's own denoising kernel (_SSILVB_WIDE_TAPS, _SSILVB_WIDE_SIGMA), and the step jitter's noise of
//      the pixel turned by 90 degrees.
//   6  far samples light every sector down to the slice's edge (_SSILVB_FAR_HORIZON: a third mask per slice,
//      SSILVB_Visibility.litMask).
//   7  each sample's light goes into the pixel's sum (SSILVB_Gather's w); the representations take the plane
//      beyond the screen's edge (SSILVB_VisibilityBeyond, _SSILVB_EDGE_PLANE).
//   8  without light the slice's weight is made after the march from the representation's mass
//      (SSILVB_VisibilityMass); SSILVB_AmbientBegin takes P's 1 / |P|, not V.
#ifndef _SSILVB_SETTINGS_FXH
#define _SSILVB_SETTINGS_FXH
#define SSILVB_VERSION 8

// ---- User-facing ---------------------------------------------------------------------------------------------

// 0 AO only | 1 + directional ambient | 2 + indirect diffuse (default) | 3 + rough specular.
// Each step adds work: 1 four ambient lookups per slice; 2 a colour and a normal fetch per contributing sample.
#ifndef SSILVB_FEATURES
  #define SSILVB_FEATURES 2
#endif
// 0 | 1: run the slice pass at half resolution (a quarter of its cost) with a depth-aware upsample.
#ifndef SSILVB_HALF_RES
  #define SSILVB_HALF_RES 0
#endif
// 1-8: levels of the grid far samples snap to: a sample 2^(3 + k) pixels away reads the depth at the centre of
// its texel of level k, so that neighbouring pixels' samples share addresses (less bandwidth); 1: every
// sample reads its own texel.
#ifndef SSILVB_DEPTH_MIPS
  #define SSILVB_DEPTH_MIPS 5
#endif
// 0 | 1: compile the per-pixel sample classification (debug view "Sample classes") and the skip counters.
// Costs two render targets.
#ifndef SSILVB_DEBUG
  #define SSILVB_DEBUG 0
#endif

// ---- For measurement (the bench's configurations; leave at their defaults in a game) -------------------------
// Their names start with an underscore, as do the headers' include guards: ReShade's overlay lists every macro an
// effect tests before defining it, except such names, so a user sees only the four settings above
// (tests/fx/test_overlay.py checks the list). The harness sets them with -D like any other.

// 0 visibility bitmask (this effect) | 1 GTAO horizons | 2 HBIL horizons: shaders/baselines/ set it, so that
// the baselines differ from SSILVB in the visibility representation and nothing else.
#ifndef _SSILVB_VISIBILITY
  #define _SSILVB_VISIBILITY 0
#endif
// The technique's name (the baselines give theirs).
#ifndef _SSILVB_TECHNIQUE
  #define _SSILVB_TECHNIQUE SSILVB
#endif
// The share of a sector that an occluded range must cover to take the sector, in (0, 0.5], at every step
// count. Undefined (default): by the steps per side (SSILVB_SectorCover): 0.05 up to Ultra's 12 steps, nearly
// the paper's ceil, "touches the sector" (Algorithm 1; the authors' SSRT3), with a margin so that a range ending
// on a sector's boundary (the half circle's edges, where samples below the tangent plane sit) takes no more;
// towards 0.5 above that | 0.5: rounded, "covers half" (the talk's most consistent choice; `<q>-round`). Over the
// 26 captures at Medium, AO MAE 0.0281 (0.5) against 0.0258 (0.05), lower on 24; README, "Sector rounding".
// (_SSILVB_SECTOR_COVER is not defined here: SSILVB/Bitmask.fxh tests whether the includer did.)
// Connected samples (SSILVB_VisibilityAdd): a sample farther than the one before it joins at SSILVB_Continuity
// times this factor, a nearer one at SSILVB_Continuity. 1 (default): the same slope both ways, and no instruction
// | e.g. 0.5 (`<q>-continuity-asym`, with continuity 4): thin objects in front of a wall are joined to it mostly by
// the farther samples, solid boxes and rooms gain mostly from the nearer ones (README, "The bitmask, and the choices
// made"); 3 VALU per sample on RDNA2.
#ifndef _SSILVB_CONTINUITY_RECEDING
  #define _SSILVB_CONTINUITY_RECEDING 1.0
#endif
// A sample nearer than the one before it, on a surface wider than the thickness's cap (both pairs of the
// DepthThickness pass's lines found no fall within it: a wall, a floor, a solid box, a step), joins at this many times
// SSILVB_Continuity's slope (SSILVB_VisibilityAdd): 1.5 (default) | 1: the slope alone everywhere
// (`<q>-no-continuity-wide`) | 2 (`<q>-continuity-wide-2`: a little more AO gained on solid rooms, more lost on
// shelves, and Ultra below dense on stairs-below). Such faces, rising towards the camera at a grazing angle, change
// depth by more than three times their lateral step between sparse samples; a thin object, narrower than the cap, and
// a farther sample join at the slope alone (README, "Joins of wide surfaces"; 4 VALU per sample on RDNA2, 5 on GCN).
#ifndef _SSILVB_CONTINUITY_WIDE
  #define _SSILVB_CONTINUITY_WIDE 1.5
#endif

// An experiment, AO alone (SSILVB_FEATURES 0), off by default (README, "Where the radius ends between samples").
// 1: the first sample beyond the search sphere, after one inside it that occluded, occludes the part of the line
// between them inside the sphere: from the previous sample's coordinate part way to its own, by where the squared
// distance reaches the radius's, where the two are one surface or it comes towards the camera. 2: half the way
// to its own, where it comes no further from the camera than the thickness (a held distance, a division and a wave
// per SIMD less than 1 on RDNA2). 0: it occludes nothing, and the surface between the last sample inside and the
// sphere is lost (sparse steps: AO too bright at the foot of walls). The GTAO baseline takes 1 too, on its horizons
// (SSILVB/Horizons.fxh; `gtao-<q>-radius-clip`), so that ratios with the clip compare representations.
#ifndef _SSILVB_RADIUS_CLIP
  #define _SSILVB_RADIUS_CLIP 0
#endif
#if _SSILVB_RADIUS_CLIP && SSILVB_FEATURES >= 1
  #error "_SSILVB_RADIUS_CLIP is an experiment for AO alone (SSILVB_FEATURES 0)"
#endif

// Thickness of a depth sample: 2 its surface's extent across the screen where that is less than model 1's (default:
// a DepthThickness pass, SSILVB/Thickness.fxh; thin poles and columns in front of a wall stop darkening it, and AO
// error no longer rises with quality on any bundled capture at 960 x 540; boards seen edge-on are taken as thin as
// their edge: README, "Thickness from the surface's extent") | 1 grows with distance, max(Thickness, growth z)
// (GT-VBGI's idea) | 0 constant (the paper). Model 2 is the bitmask's: the horizon baselines have no thickness.
#ifndef _SSILVB_THICKNESS_MODEL
  #define _SSILVB_THICKNESS_MODEL 2
#endif
#if _SSILVB_THICKNESS_MODEL == 2 && _SSILVB_VISIBILITY == 0
  #define _SSILVB_THICKNESS_PASS 1
#else
  #define _SSILVB_THICKNESS_PASS 0
#endif
// The depth difference that joins consecutive samples (the connection test), per unit of the thickness: 1 the same
// (default) | e.g. 0.5 with _SSILVB_THICKNESS_GROWTH 0.2 (`<q>-thickness-0.2-join`): wide surfaces' back faces twice
// as deep, the joins as before (a thin object in front of a wide wall would otherwise join it; README, "Thickness
// from the surface's extent"); 1 VALU per sample on RDNA2.
#ifndef _SSILVB_THICKNESS_JOIN
  #define _SSILVB_THICKNESS_JOIN 1.0
#endif
// With _SSILVB_THICKNESS_MODEL 1 and 2: thickness per unit of depth (0.1: an object 5 m away is taken as 0.5 m thick).
#ifndef _SSILVB_THICKNESS_GROWTH
  #define _SSILVB_THICKNESS_GROWTH 0.1
#endif
// _SSILVB_BACK_GROWTH, undefined by default (an experiment): with model 2, the cap grows as max(Thickness, this z)
// for back faces, so that surfaces wider than it lie deeper, while joins keep the growing model's thickness
// (README, "Thickness from the surface's extent"; `<q>-thickness-back-0.2`).
// _SSILVB_THICKNESS_HALF_WIDTH, undefined by default (an experiment): a line whose one side leaves the screen and
// whose other side falls takes twice that side's half-width, where it said nothing (the cap): a pole's pixels near
// the screen's top and bottom edges are thin too (`<q>-thickness-back-0.2-half`).
// With model 2, the side-face bound (SSILVB_SideFaceBound): where a face ends in a fall and its side, perpendicular
// to it, would turn towards the camera, the frame would show that side for as deep as the object is; so the object
// is no deeper than the part of it the walk saw and the gap it stepped over, and the thickness (along the view ray)
// no more than that over |dot(V, n)|. A board seen face-on (a slatted seat, a table top, a shelf seen from above) is
// taken as thin as its edge shows, where its extent says the cap: 0 (default): the extent alone | 1
// (`<q>-thickness-sides`): AO converges at dense on the boards where the extent over-darkens what lies under them;
// with the footprint below (sparse samples miss a thin board), equal or lower in the mean at every quality over 43
// scenes at 320 x 180 and the 26 bench captures at 960 x 540, but worse at Medium and Ultra over the three made for it
// (holdout-picnic the most, at both sizes), and 6 VALU per sample. README, "Boards seen face-on".
#ifndef _SSILVB_THICKNESS_SIDES
  #define _SSILVB_THICKNESS_SIDES 0
#endif
// Its details: a walk's direction within acos(_SSILVB_SIDE_ALIGN) of the side's motion on screen (along another,
// the edge it crosses may be one whose side turns away: the end of a box); up to _SSILVB_SIDE_REFINE pixels after
// the walk's last tap on the surface tapped one by one, for the fall's pixel; the gap taken as its pixels less
// _SSILVB_SIDE_GAP_OFFSET (the side, unseen, lies anywhere in the gap: half of it on average).
#ifndef _SSILVB_SIDE_ALIGN
  #define _SSILVB_SIDE_ALIGN 0.9
#endif
#ifndef _SSILVB_SIDE_REFINE
  #define _SSILVB_SIDE_REFINE 3
#endif
#ifndef _SSILVB_SIDE_GAP_OFFSET
  #define _SSILVB_SIDE_GAP_OFFSET 0.5
#endif
// With the bound, a board's sample in the slice pass (SSILVB_VisibilityAdd) stands for the surface between it and the
// previous sample: its back face as deep as this many times the depth a surface receding at the joins' slope
// (SSILVB_Continuity) spans over their lateral distance, up to the cap. 1 (with the bound) | 0: the bound alone, and
// sparse samples miss the board (README, "Boards seen face-on").
#ifndef _SSILVB_SIDE_FOOTPRINT
  #define _SSILVB_SIDE_FOOTPRINT 1.0
#endif
// _SSILVB_WIDE_FOOTPRINT, undefined by default (an experiment, without the side-face bound): the footprint for every
// surface wider than the cap, beyond it: a wide sample's back face max(cap, min(z, this many times the depth a surface
// receding at the joins' slope spans over its lateral distance from the previous sample)). At 3 the bitmask's AO
// alone is behind GTAO's at Medium on none of the 26 test captures, but worse in the mean at Medium and Ultra: it
// over-darkens where a horizon does (`ao-<q>-wide-footprint`; README, "Thickness from the surface's extent").
// What a far sample (beyond the AO radius: indirect light only) lights: 1 every sector from its front face down
// to the slice's edge, as a horizon does (default; the sectors its own bitmask leaves open below it look at
// what it hides, of which the frame shows nothing) | 0 the sectors of its bitmask, as a near sample. Directional
// ambient sees the bitmask either way.
#ifndef _SSILVB_FAR_HORIZON
  #define _SSILVB_FAR_HORIZON 1
#endif
// What a far sample reads as depth: 1 full-resolution depth at the centre of the coarse texel (of the
// SSILVB_DEPTH_MIPS levels) it falls in (default: a real surface; neighbouring pixels' samples still share an
// address, and the view depth needs no mips) | 0 the depth mips, box-filtered by the runtime: a thin object
// averaged with the wall behind it is a phantom occluder half-way between, and AO error rose with the sample
// count on thin geometry (README, "Depth for far samples").
#ifndef _SSILVB_DEPTH_FILTER
  #define _SSILVB_DEPTH_FILTER 1
#endif
// The DepthThickness pass marks a surface wider than the thickness's cap by a negative thickness, so that the one
// fetch a sample makes says both (_SSILVB_CONTINUITY_WIDE); the box-filtered mips (_SSILVB_DEPTH_FILTER 0) would
// average the signs, and there no mark is made.
#define SSILVB_THICKNESS_WIDE_SIGN (_SSILVB_THICKNESS_PASS && _SSILVB_DEPTH_FILTER == 1)
// 1 (default): where a slice leaves the screen, one last sample at the screen's edge (the surface there is
// known; AO near the borders was too bright) | 0: the side ends at the last sample on screen. README, "Where a
// slice leaves the screen".
#ifndef _SSILVB_OFFSCREEN_EDGE
  #define _SSILVB_OFFSCREEN_EDGE 1
#endif
// 1 (default): where a slice leaves the screen, the surface at the screen's edge is taken to go on beyond it, as a
// plane (SSILVB_EdgePlane): the directions to its continuation are occluded for directional ambient and lit with
// its radiance | 2: the same also where a side's march ends on screen, with its last sample | 0: only what the
// samples on screen found. With both planes, indirect light came closer to the truth on 25 of the 26 bundled
// captures and all 14 held-out scenes, the frame on 19 and 8 (mean final FLIP lower on both sets); on RDNA2 the
// default has HBIL's waves per SIMD (14): README, "Both planes, the default".
#ifndef _SSILVB_EDGE_PLANE
  #define _SSILVB_EDGE_PLANE 1
#endif
// 1 (default): where a slice leaves the screen, that plane occludes AO too, the part of it inside the AO radius, at
// every feature level and in both representations (SSILVB_VisibilityBeyondAO) | 0: AO keeps what its samples
// found. With the plane for light, AO error fell on all 14 held-out scenes and 20 of the 26 bundled captures
// (higher by at most 1.1 % on five, by 9 % on pole's 0.0022): README, "Both planes, the default".
#ifndef _SSILVB_EDGE_PLANE_AO
  #define _SSILVB_EDGE_PLANE_AO 1
#endif
// Indirect light's own denoising kernel (SSILVB.fx, PS_IndirectRows): taps on each side, in slice texels, and its
// Gaussian's sigma in pixels; 0 taps: the 5 x 5 kernel of AO alone (before). On the 18 bench captures its design
// was not chosen on, 9 / 6 gave final FLIP 0.0959 against 0.0968 without it, and 12 / 8 the same (README, "Noise").
#ifndef _SSILVB_WIDE_TAPS
  #define _SSILVB_WIDE_TAPS 9
#endif
#ifndef _SSILVB_WIDE_SIGMA
  #define _SSILVB_WIDE_SIGMA 6.0
#endif
// The skips, 1 (default) | 0 only to measure what each saves: sky pixels; samples after a full mask; the
// fetches of samples that set no new sector; pixels whose radius covers no other pixel.
#ifndef _SSILVB_SKIP_SKY
  #define _SSILVB_SKIP_SKY 1
#endif
#ifndef _SSILVB_SKIP_FULLMASK
  #define _SSILVB_SKIP_FULLMASK 1
#endif
#ifndef _SSILVB_SKIP_NONEW
  #define _SSILVB_SKIP_NONEW 1
#endif
#ifndef _SSILVB_SKIP_TINY
  #define _SSILVB_SKIP_TINY 1
#endif
// 1: the slice pass's fetch-only twin (SSILVB/Roofline.fxh): the same fetches, none of the math. The bench's
// memory floor, not an image.
#ifndef _SSILVB_FETCH_ONLY
  #define _SSILVB_FETCH_ONLY 0
#endif

#endif // _SSILVB_SETTINGS_FXH
