// SSILVB: screen-space indirect lighting with a visibility bitmask, for ReShade, GShade and vkBasalt.
//
// Method: O. Therrien, Y. Levesque, G. Gilet, "Screen Space Indirect Lighting with Visibility Bitmask",
// The Visual Computer 2023 (arXiv 2301.11376). This file is the only description of the pipeline: ReShade
// compiles it in a game, and the SSILVB harness compiles the very same file to measure it.
//
// Reads only the game's colour and depth buffers. Honours the global RESHADE_DEPTH_* settings.
//
// Sections: 1 preprocessor settings, 2 UI uniforms, 3 textures and samplers, 4 helpers and accessors,
// 5 pixel shaders, 6 technique. Passes are named after what they produce; the same name is used for the
// entry point (PS_<Name>), the render target (SSILVB_<Name>Tex, SSILVB_<Name><Part>Tex) and the harness's
// timing row.
//
// Licence: MIT (see LICENSE).

// =============================================================================================================
// 1. Preprocessor settings (ReShade shows those whose names are 8+ characters and do not start with "_")
// =============================================================================================================

// Every compile-time setting, with its default, range, effect and cost, is in SSILVB/Settings.fxh. The ones
// for users: SSILVB_FEATURES (0 AO | 1 + directional ambient | 2 + indirect light, default | 3 + specular),
// SSILVB_HALF_RES (0 | 1), SSILVB_DEPTH_MIPS (1-8, default 5), SSILVB_DEBUG (0 | 1).
#include "SSILVB/Settings.fxh"
#if !defined(SSILVB_VERSION) || SSILVB_VERSION != 8
  #error "SSILVB.fx needs the SSILVB/*.fxh headers of its own release: copy the whole SSILVB folder of this release"
#endif
#include "SSILVB/Host.fxh"
#include "SSILVB/Color.fxh"
#include "SSILVB/Depth.fxh"
#include "SSILVB/Normals.fxh"
#include "SSILVB/Sampling.fxh"
#include "SSILVB/Denoise.fxh"
#include "SSILVB/Composite.fxh"

#if SSILVB_HALF_RES
  #define _SSILVB_SLICE_SCALE 2
#else
  #define _SSILVB_SLICE_SCALE 1
#endif
#define _SSILVB_SLICE_WIDTH (BUFFER_WIDTH / _SSILVB_SLICE_SCALE)
#define _SSILVB_SLICE_HEIGHT (BUFFER_HEIGHT / _SSILVB_SLICE_SCALE)

// =============================================================================================================
// 2. UI uniforms
// =============================================================================================================
// `capture = "key"` is not a ReShade annotation (ReShade ignores it): it tells the harness which metadata key
// of a captured frame sets this uniform, so the capture format needs no list of SSILVB's uniforms.

uniform float SSILVB_FovY <
    ui_type = "slider"; ui_min = 5.0; ui_max = 170.0; ui_step = 0.1; ui_units = " deg";
    ui_label = "Field of view";
    ui_tooltip = "The game's field of view (vertical unless set otherwise below it). Wrong values bend\n"
                 "reconstructed normals and stretch the sampling radius across the screen.";
    ui_category = "Camera";
    capture = "fov_y_degrees";
> = 60.0;

uniform int SSILVB_FovInput <
    ui_type = "combo";
    ui_items = "Vertical\0Horizontal, at this screen's aspect\0Horizontal at 4:3\0Horizontal at 16:9\0";
    ui_label = "Field of view is";
    ui_tooltip = "What the game's field-of-view setting measures. Most games show a horizontal FOV; Hor+ games\n"
                 "(most modern ones) keep the vertical FOV of a reference aspect, often 4:3 or 16:9.";
    ui_category = "Camera";
    capture = "fov_input"; // a capture's FOV is vertical: the harness and presets made from captures write 0
> = 0;

uniform float SSILVB_NearPlane <
    ui_type = "drag"; ui_min = 0.001; ui_max = 100.0; ui_step = 0.001; ui_units = " m";
    ui_label = "Near plane distance";
    ui_tooltip = "The game's near clip distance. It sets the scale of view space: with it right, and\n"
                 "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE set to far / near, radii are in metres.";
    ui_category = "Camera";
    capture = "near";
> = 0.1;

uniform float SSILVB_NearExclude <
    ui_type = "drag"; ui_min = 0.0; ui_max = 10.0; ui_step = 0.01; ui_units = " m";
    ui_label = "Leave nearer pixels untouched";
    ui_tooltip = "Pixels nearer than this keep the game's look and cost nothing: a first-person weapon, or a\n"
                 "HUD the game draws into depth. 0: none.";
    ui_category = "Range";
> = 0.0;

uniform float SSILVB_FadeStart <
    ui_type = "drag"; ui_min = 0.0; ui_max = 10000.0; ui_step = 1.0; ui_units = " m";
    ui_label = "Fade out from";
    ui_tooltip = "The effect fades out from this distance to the next, so far geometry and the horizon keep\n"
                 "the game's look (and fog is not darkened).";
    ui_category = "Range";
> = 0.0;

uniform float SSILVB_FadeEnd <
    ui_type = "drag"; ui_min = 0.0; ui_max = 10000.0; ui_step = 1.0; ui_units = " m";
    ui_label = "Fade out to";
    ui_tooltip = "Beyond this distance the frame is left untouched, and those pixels cost nothing. 0: no fade.";
    ui_category = "Range";
> = 0.0;

uniform int SSILVB_Quality <
    ui_type = "combo"; ui_items = "Low (1 x 4)\0Medium (2 x 6)\0High (3 x 8)\0Ultra (4 x 12)\0Custom\0";
    ui_label = "Quality";
    ui_tooltip = "Slices per pixel x samples per side of each slice. Custom uses the two sliders below.";
    ui_category = "Quality";
> = 1;

uniform int SSILVB_CustomSlices <
    ui_type = "slider"; ui_min = 1; ui_max = 16;
    ui_label = "Custom slices";
    ui_tooltip = "Slices per pixel when Quality is Custom. Cost grows linearly.";
    ui_category = "Quality";
> = 2;

uniform int SSILVB_CustomSteps <
    ui_type = "slider"; ui_min = 1; ui_max = 32;
    ui_label = "Custom steps";
    ui_tooltip = "Samples on each side of a slice when Quality is Custom. Cost grows linearly.";
    ui_category = "Quality";
> = 6;

uniform int SSILVB_CustomFarSteps <
    ui_type = "slider"; ui_min = 0; ui_max = 32;
    ui_label = "Custom far steps";
    ui_tooltip = "Samples on each side of a slice between the occlusion radius and the indirect light radius,\n"
                 "when Quality is Custom (indirect light only). Cost grows linearly.";
    ui_category = "Quality";
> = 3;

uniform float SSILVB_IndirectRadius <
    ui_type = "drag"; ui_min = 0.05; ui_max = 50.0; ui_step = 0.01; ui_units = " m";
    ui_label = "Indirect light radius";
    ui_tooltip = "How far from a pixel indirect light is gathered (the far steps of each quality level go out\n"
                 "to it), in metres when the camera settings are right. Below the occlusion radius it is the\n"
                 "occlusion radius. Light from surfaces beyond it stays the game's own ambient light.";
    ui_category = "Sampling";
> = 10.0; // README, "Where the bounce comes from": 8 m left the median indirect bias at -0.51

uniform float SSILVB_Radius <
    ui_type = "drag"; ui_min = 0.05; ui_max = 50.0; ui_step = 0.01; ui_units = " m";
    ui_label = "Occlusion radius";
    ui_tooltip = "How far from a pixel occluders and light sources are searched, in view-space units\n"
                 "(metres when the camera settings are right). Larger radii cost more bandwidth.";
    ui_category = "Sampling";
    capture = "ao_radius";
> = 1.5;

uniform float SSILVB_Thickness <
    ui_type = "drag"; ui_min = 0.001; ui_max = 10.0; ui_step = 0.001; ui_units = " m";
    ui_label = "Thickness";
    ui_tooltip = "Thickness of what is on screen, or 0.1 x its distance where that is more; objects narrower\n"
                 "across the screen than that (poles, fences) are taken as thick as they are wide.\n"
                 "Thin values let light pass behind objects (the point of the bitmask); thick values approach\n"
                 "horizon-based AO.";
    ui_category = "Sampling";
> = 0.25;

uniform float SSILVB_Continuity <
    ui_type = "slider"; ui_min = 0.0; ui_max = 8.0; ui_step = 0.1;
    ui_label = "Surface continuity";
    ui_tooltip = "How steeply depth may change between two neighbouring samples (per unit of distance\n"
                 "across the screen) for them to count as one surface whose gap is occluded too. Higher\n"
                 "values darken creases and walls seen at grazing angles; lower ones keep light passing\n"
                 "behind thin objects. 0 joins only samples closer in depth than the thickness.";
    ui_category = "Sampling";
> = 3.0;

uniform float SSILVB_StepPower <
    ui_type = "slider"; ui_min = 1.0; ui_max = 3.0; ui_step = 0.05;
    ui_label = "Step distribution";
    ui_tooltip = "1 spaces samples evenly; higher values put more of them near the pixel.";
    ui_category = "Sampling";
> = 2.0;

uniform int SSILVB_Composite <
    ui_type = "combo"; ui_items = "Accurate\0Classic\0";
    ui_label = "Composite";
    ui_tooltip = "Accurate (default): occlusion removes only the ambient share of the frame, and the indirect\n"
                 "light brought back in those directions is lit with an albedo estimate.\n"
                 "Classic: the look of popular AO effects: the whole frame, direct light included, is\n"
                 "multiplied by the occlusion, and the bounce is tinted by the frame's own colour.";
    ui_category = "Lighting";
> = 0;

uniform float SSILVB_Albedo <
    ui_type = "slider"; ui_min = 0.05; ui_max = 0.95; ui_step = 0.01;
    ui_label = "Typical albedo";
    ui_tooltip = "The albedo assumed for surfaces whose albedo the frame cannot tell: sunlit surfaces, and\n"
                 "surfaces in black shadow. Higher values give more indirect light. (Accurate composite.)";
    ui_category = "Lighting";
> = 0.5;

uniform int SSILVB_AmbientLevelSource <
    ui_type = "combo";
    ui_items = "From the frame (sky and darkest surfaces)\0From the sky\0From the darkest surfaces\0Set below\0";
    ui_label = "Ambient level";
    ui_tooltip = "How bright the game's ambient light is. From the frame (the default): the lower of what the\n"
                 "sky and the darkest surfaces say, read anew each frame. From the sky: for games whose shadows\n"
                 "are lit by more than ambient light. From the darkest surfaces: for games whose sky box is not\n"
                 "their ambient light. Set below: a fixed level for a game whose lighting you know (no\n"
                 "frame-to-frame change). Debug view 'Ambient share' shows the result. (Accurate composite.)";
    ui_category = "Lighting";
> = 0;

uniform float SSILVB_AmbientLevel <
    ui_type = "drag"; ui_min = 0.0; ui_max = 10.0; ui_step = 0.001;
    ui_label = "Ambient level (fixed)";
    ui_tooltip = "The luminance (linear) of a surface of typical albedo lit by ambient light alone, when the\n"
                 "ambient level is set here. 0: the game has no ambient light (black shadows).";
    ui_category = "Lighting";
> = 0.1;

uniform float SSILVB_GameAO <
    ui_type = "slider"; ui_min = 0.0; ui_max = 1.0; ui_step = 0.01;
    ui_label = "Game's own ambient occlusion";
    ui_tooltip = "How much of the occlusion the game already applies to its ambient light (its own SSAO or\n"
                 "baked AO): that part is not applied twice. (Accurate composite.)";
    ui_category = "Lighting";
> = 0.0;

uniform float SSILVB_AOStrength <
    ui_type = "slider"; ui_min = 0.0; ui_max = 1.0; ui_step = 0.01;
    ui_label = "Occlusion strength";
    ui_tooltip = "How much of the (directional) occlusion darkens the frame. 1 applies it fully.";
    ui_category = "Lighting";
> = 1.0;

uniform float SSILVB_IndirectStrength <
    ui_type = "slider"; ui_min = 0.0; ui_max = 4.0; ui_step = 0.01;
    ui_label = "Indirect light strength";
    ui_tooltip = "Scale of the diffuse bounce. 1 is the physically normalised bounce, with the frame's\n"
                 "colour standing for surface albedo.";
    ui_category = "Lighting";
    output = "without_bounce:0"; // the frame with this at 0: the bench splits what the composite did by it
> = 1.0;

uniform int SSILVB_AmbientSource <
    ui_type = "combo"; ui_items = "Constant colour\0Sky / ground gradient\0Frame colour (adaptive)\0";
    ui_label = "Ambient source";
    ui_tooltip = "How the game's ambient light varies with direction, which weights the occlusion of each\n"
                 "direction. Constant (the default): the same from everywhere, as most games' ambient term.\n"
                 "Sky / ground gradient: the two colours below. Frame colour: the blurred frame in that\n"
                 "direction.";
    ui_category = "Lighting";
> = 0;

uniform float3 SSILVB_SkyColor <
    ui_type = "color"; ui_label = "Sky / constant ambient colour";
    ui_tooltip = "Ambient light from above (gradient source), or from everywhere (constant source).";
    ui_category = "Lighting";
> = float3(0.55, 0.65, 0.8);

uniform float3 SSILVB_GroundColor <
    ui_type = "color"; ui_label = "Ground ambient colour";
    ui_tooltip = "Ambient light from below (gradient source).";
    ui_category = "Lighting";
> = float3(0.35, 0.3, 0.25);

uniform float SSILVB_SpecularStrength <
    ui_type = "slider"; ui_min = 0.0; ui_max = 2.0; ui_step = 0.01;
    ui_label = "Specular strength";
    ui_tooltip = "Scale of rough specular from the same samples (needs SSILVB_FEATURES 3).";
    ui_category = "Lighting";
> = 0.25;

uniform float SSILVB_Roughness <
    ui_type = "slider"; ui_min = 0.2; ui_max = 1.0; ui_step = 0.01;
    ui_label = "Specular roughness";
    ui_tooltip = "GGX roughness of the specular lobe. Screen-space samples suit rough lobes only.";
    ui_category = "Lighting";
> = 0.6;

uniform int SSILVB_DebugView <
    ui_type = "combo";
    ui_items = "Off\0View depth\0Normals\0Ambient occlusion\0Directional ambient\0Indirect light\0Specular\0Bitmask occupancy\0Sample classes\0Ambient share\0Albedo estimate\0Depth over image\0Metric grid\0Thickness\0";
    ui_label = "Debug view";
    ui_tooltip = "View depth: grey, logarithmic from the near plane to the far plane.\n"
                 "Normals: view space, x right = red, y up = green, towards the camera = blue.\n"
                 "Sample classes (SSILVB_DEBUG 1): cyan rejected, red occlusion only, dark contributing.\n"
                 "Ambient share: the part of the frame the accurate composite takes for ambient light.\n"
                 "Albedo estimate: the albedo the accurate composite lights the indirect light with.\n"
                 "Depth over image: depth's edges must lie on the image's. Upside down or mirrored: set\n"
                 "RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN or _IS_MIRRORED; near bright, far dark: _IS_REVERSED.\n"
                 "Metric grid: lines every metre on surfaces. With the field of view and the near plane right,\n"
                 "they make squares on floors and walls; a wrong FOV stretches them across the screen.\n"
                 "Thickness: each pixel's thickness (its surface's extent across the screen) over the cap,\n"
                 "white as thick as that, darker thinner (poles, boards).";
    ui_category = "Debug";
    output = "ambient_share:9 albedo:10"; // the debug views that show an estimate of the accurate composite
> = 0;

// The quality presets: the one table the UI, presets/ and the bench share.
// (slices, steps per side within the AO radius, far steps per side out to the indirect radius).
static const int3 SSILVB_QUALITY[4] = { int3(1, 4, 2), int3(2, 6, 3), int3(3, 8, 4), int3(4, 12, 4) };

// =============================================================================================================
// 3. Textures and samplers
// =============================================================================================================
// `output = "name:channels ..."` is not a ReShade annotation either: it tells the harness which texture and
// channels hold each result (AO, indirect light, the skip counters), so it needs no list of SSILVB's textures.
// (The slice pass's own output, before the denoiser, as noisy_*.)
#if _SSILVB_FETCH_ONLY
  #define _SSILVB_RESULTS "" // the fetch-only twin makes no image
  #define _SSILVB_NOISY_RESULTS ""
#elif SSILVB_FEATURES >= 2 && _SSILVB_VISIBILITY != 1
  #define _SSILVB_RESULTS "indirect:rgb ao:a"
  #define _SSILVB_NOISY_RESULTS "noisy_indirect:rgb noisy_ao:a"
#else
  #define _SSILVB_RESULTS "ao:a"
  #define _SSILVB_NOISY_RESULTS "noisy_ao:a"
#endif
// Indirect light's own wider kernel (PS_IndirectRows), where there is indirect light to denoise.
#if SSILVB_FEATURES >= 2 && _SSILVB_VISIBILITY != 1 && _SSILVB_WIDE_TAPS > 0 && !_SSILVB_FETCH_ONLY
  #define _SSILVB_WIDE 1
#else
  #define _SSILVB_WIDE 0
#endif

// ReShade shares textures of one name between all loaded effects, so each technique names its own (the
// baselines loaded beside SSILVB would otherwise render into its textures): SSILVB_ViewDepthTex for SSILVB,
// SSILVB_GTAO_ViewDepthTex for the GTAO baseline. The back buffer and depth are meant to be shared.
#define _SSILVB_PASTE(a, b) a##b
#define _SSILVB_NAMED(a, b) _SSILVB_PASTE(a, b)
#define _SSILVB_TEX(name) _SSILVB_NAMED(_SSILVB_TECHNIQUE, name)

texture SSILVB_ColorTex : COLOR;
texture SSILVB_DepthTex : DEPTH;
// View-space z in SSILVB_NearPlane units (32-bit: 16-bit depth visibly degrades reconstruction, XeGTAO notes);
// mips only with _SSILVB_DEPTH_FILTER 0 (far samples read full-resolution depth by default).
#if _SSILVB_DEPTH_FILTER == 1
  #define _SSILVB_VIEW_DEPTH_MIPS 1 // full-resolution depth for every sample (SSILVB/Settings.fxh)
#else
  #define _SSILVB_VIEW_DEPTH_MIPS SSILVB_DEPTH_MIPS
#endif
texture _SSILVB_TEX(_ViewDepthTex) { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = R32F; MipLevels = _SSILVB_VIEW_DEPTH_MIPS; };
#if _SSILVB_THICKNESS_PASS
// What the slice pass's samples read, in one fetch: view z (x) and the surface's thickness there (y, view units;
// SSILVB/Thickness.fxh). 64 bits a texel where depth alone is 32.
texture _SSILVB_TEX(_DepthThicknessTex) { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RG32F; MipLevels = _SSILVB_VIEW_DEPTH_MIPS; };
#endif
// View-space normal in xyz.
texture _SSILVB_TEX(_NormalsTex) { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA16F; };
#if SSILVB_FEATURES >= 1
// The frame in linear light, with mips: light for indirect samples and the adaptive ambient source.
texture _SSILVB_TEX(_RadianceTex) { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA16F; MipLevels = 7; };
// The directional ambient's sub-region directions against the slice's normal angle: cos (row 0) and sin
// (row 1) of the 4 quantile angles (SSILVB_CosineAngle in SSILVB/Sampling.fxh).
texture _SSILVB_TEX(_QuantilesTex) { Width = 64; Height = 2; Format = RGBA32F; };
#endif
// Slice pass: indirect light (rgb) and AO (a); directional ambient occlusion ratio; specular; debug.
texture _SSILVB_TEX(_SlicesTex) < output = _SSILVB_NOISY_RESULTS; > { Width = _SSILVB_SLICE_WIDTH; Height = _SSILVB_SLICE_HEIGHT; Format = RGBA16F; };
texture _SSILVB_TEX(_SlicesAmbientTex) { Width = _SSILVB_SLICE_WIDTH; Height = _SSILVB_SLICE_HEIGHT; Format = RGBA16F; };
// Indirect light blurred along rows (IndirectRows), at the slice pass's resolution.
texture _SSILVB_TEX(_IndirectRowsTex) { Width = _SSILVB_SLICE_WIDTH; Height = _SSILVB_SLICE_HEIGHT; Format = RGBA16F; };
texture _SSILVB_TEX(_DenoisedTex) < output = _SSILVB_RESULTS; > { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA16F; };
texture _SSILVB_TEX(_DenoisedAmbientTex) { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA16F; };
// Frame statistics for the accurate composite: over a 64 x 32 grid of 4 x 4 taps, the fractions of sky, of
// surfaces and of surfaces below a ladder of luminance thresholds, and the sky's luminance; their top mip holds
// the means over the frame (SSILVB/Composite.fxh).
texture _SSILVB_TEX(_LevelsTex) { Width = 64; Height = 32; Format = RGBA16F; MipLevels = 7; };
texture _SSILVB_TEX(_LevelsCdf0Tex) { Width = 64; Height = 32; Format = RGBA16F; MipLevels = 7; };
texture _SSILVB_TEX(_LevelsCdf1Tex) { Width = 64; Height = 32; Format = RGBA16F; MipLevels = 7; };
texture _SSILVB_TEX(_LevelsCdf2Tex) { Width = 64; Height = 32; Format = RGBA16F; MipLevels = 7; };
texture _SSILVB_TEX(_LevelsFineTex) { Width = 64; Height = 32; Format = RGBA16F; MipLevels = 7; };
texture _SSILVB_TEX(_LevelsFine1Tex) { Width = 64; Height = 32; Format = RGBA16F; MipLevels = 7; };
#if SSILVB_DEBUG
// Sample classes (rejected, occlusion only, contributing, mask occupancy) and what each skip skipped (sky
// pixel, tiny-radius pixel, samples after a full mask, samples off screen), for the debug views and the bench.
texture _SSILVB_TEX(_SlicesDebugTex) < output = "nonew_samples:r"; > { Width = _SSILVB_SLICE_WIDTH; Height = _SSILVB_SLICE_HEIGHT; Format = RGBA8; };
texture _SSILVB_TEX(_SlicesSkipsTex) < output = "sky_pixels:r tiny_radius_pixels:g fullmask_samples:b offscreen_samples:a"; > { Width = _SSILVB_SLICE_WIDTH; Height = _SSILVB_SLICE_HEIGHT; Format = RGBA8; };
#endif

sampler sSSILVB_ColorTex { Texture = SSILVB_ColorTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_DepthTex { Texture = SSILVB_DepthTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_ViewDepthTex { Texture = _SSILVB_TEX(_ViewDepthTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
#if _SSILVB_THICKNESS_PASS
sampler sSSILVB_DepthThicknessTex { Texture = _SSILVB_TEX(_DepthThicknessTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
#endif
sampler sSSILVB_NormalsTex { Texture = _SSILVB_TEX(_NormalsTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
#if SSILVB_FEATURES >= 1
sampler sSSILVB_RadianceTex { Texture = _SSILVB_TEX(_RadianceTex); MagFilter = LINEAR; MinFilter = LINEAR; MipFilter = POINT; };
sampler sSSILVB_QuantilesTex { Texture = _SSILVB_TEX(_QuantilesTex); MagFilter = LINEAR; MinFilter = LINEAR; MipFilter = POINT; };
#endif
sampler sSSILVB_SlicesTex { Texture = _SSILVB_TEX(_SlicesTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_SlicesAmbientTex { Texture = _SSILVB_TEX(_SlicesAmbientTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_IndirectRowsTex { Texture = _SSILVB_TEX(_IndirectRowsTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_DenoisedTex { Texture = _SSILVB_TEX(_DenoisedTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_DenoisedAmbientTex { Texture = _SSILVB_TEX(_DenoisedAmbientTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_LevelsTex { Texture = _SSILVB_TEX(_LevelsTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_LevelsCdf0Tex { Texture = _SSILVB_TEX(_LevelsCdf0Tex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_LevelsCdf1Tex { Texture = _SSILVB_TEX(_LevelsCdf1Tex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_LevelsCdf2Tex { Texture = _SSILVB_TEX(_LevelsCdf2Tex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_LevelsFineTex { Texture = _SSILVB_TEX(_LevelsFineTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_LevelsFine1Tex { Texture = _SSILVB_TEX(_LevelsFine1Tex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
#if SSILVB_DEBUG
sampler sSSILVB_SlicesDebugTex { Texture = _SSILVB_TEX(_SlicesDebugTex); MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
#endif

// =============================================================================================================
// 4. Helpers and the accessors of SSILVB/Slices.fxh
// =============================================================================================================

static const float2 SSILVB_PixelSize = float2(BUFFER_RCP_WIDTH, BUFFER_RCP_HEIGHT);

// Fullscreen triangle; uv (0,0) is the top-left corner of the screen.
void SSILVB_VS(in uint id : SV_VertexID, out float4 position : SV_Position, out float2 uv : TEXCOORD0)
{
    uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0);
    position = float4(uv * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}

// tan(fov / 2) along x and y of the game's camera, from its field of view as the user gave it.
float2 SSILVB_CameraTanHalfFov() { return SSILVB_TanHalfFov(SSILVB_VerticalFov(SSILVB_FovY, SSILVB_FovInput)); }

float2 SSILVB_PixelUV(int2 p) { return (float2(p) + 0.5) * SSILVB_PixelSize; }

float SSILVB_FetchViewZ(float2 uv, float lod) { return tex2Dlod(sSSILVB_ViewDepthTex, float4(uv, 0.0, lod)).x; }

#if _SSILVB_THICKNESS_PASS
float2 SSILVB_FetchDepthThickness(float2 uv, float lod)
{
    return tex2Dlod(sSSILVB_DepthThicknessTex, float4(uv, 0.0, lod)).xy;
}
#endif
float3 SSILVB_FetchNormal(float2 uv) { return tex2Dlod(sSSILVB_NormalsTex, float4(uv, 0.0, 0.0)).xyz; }

#if SSILVB_FEATURES >= 1
float3 SSILVB_FetchRadiance(float2 uv, float lod) { return tex2Dlod(sSSILVB_RadianceTex, float4(uv, 0.0, lod)).rgb; }

bool SSILVB_AmbientIsConstant() { return SSILVB_AmbientSource == 0; }
float3 SSILVB_AmbientConstant() { return SSILVB_SkyColor; }

// The table's entry i holds normal angle ((i + 0.5) / 64 - 0.5) pi: linear filtering between entries, the
// edges held beyond the outer half-entries (pi / 128 from +-pi/2).
void SSILVB_FetchQuantiles(float n, out float4 cosT, out float4 sinT)
{
    float u = n * (1.0 / SSILVB_PI) + 0.5;
    cosT = tex2Dlod(sSSILVB_QuantilesTex, float4(u, 0.25, 0.0, 0.0));
    sinT = tex2Dlod(sSSILVB_QuantilesTex, float4(u, 0.75, 0.0, 0.0));
}

// Ambient light of one slice's directions w = cos t V + sin t ortho (the sub-regions' centre directions,
// SSILVB_SliceAmbient): what their lookups share, once per slice. The frame-colour lookup reads the blurred frame
// where the point one radius away along w lands on screen, q = P + radius w, at uv = 0.5 + (0.5, -0.5) q.xy /
// (q.z tanHalfFov): in coordinates scaled by (0.5 / tanHalfFov.x, -0.5 / tanHalfFov.y, 1), uv = 0.5 + q.xy / q.z,
// and q = p + cos t v + sin t o. (Looked up from w alone, the slice loop's own body at Medium measured 306 VALU on
// RDNA2, 277 this way; with the FOV's tangents recomputed from the uniform at each lookup, 460.)
struct SSILVB_AmbientSlice
{
    float3 p;     // P, scaled
    float3 v;     // radius V, scaled
    float3 o;     // radius ortho, scaled
    float2 y;     // half the y of V and of ortho: the sky gradient's blend is 0.5 + w.y / 2
    float zMin;   // nearer than this, q is towards the camera or behind it: nothing on screen says what is there
};

SSILVB_AmbientSlice SSILVB_AmbientBegin(float3 P, float invLen, float3 ortho, float2 tanHalfFov)
{
    SSILVB_AmbientSlice a;
    float3 scale = float3(0.5 / tanHalfFov.x, -0.5 / tanHalfFov.y, 1.0);
    a.p = P * scale;
    // V = -P invLen, by scalar factors of P rather than from V: read from V, the compiler held V (3 registers)
    // through every slice's march for this, the other side of a uniform branch at default settings
    a.v = a.p * (-SSILVB_Radius * invLen);
    a.o = (SSILVB_Radius * ortho) * scale;
    a.y = float2(P.y * (-0.5 * invLen), 0.5 * ortho.y);
    a.zMin = 0.05 * P.z;
    return a;
}

// Ambient light arriving along w = cosT V + sinT ortho of the slice `a` was begun for. (Written with one select
// of the sky gradient's blend and one of the frame's colour, not a return per source: the source is a uniform,
// and the compiler predicates these small branches, a select per channel and return.)
float3 SSILVB_AmbientAlong(SSILVB_AmbientSlice a, float cosT, float sinT)
{
    // The constant sky is the gradient's top (lerp(ground, sky, 1) = sky to a rounding; where the slice pass
    // knows the ambient light is constant it reads SSILVB_AmbientConstant instead).
    float blend = SSILVB_AmbientSource == 0 ? 1.0 : saturate(cosT * a.y.x + (sinT * a.y.y + 0.5));
    float3 gradient = lerp(SSILVB_GroundColor, SSILVB_SkyColor, blend);
    float3 q = a.p + cosT * a.v + sinT * a.o;
    // The frame's colour replaces the gradient, not a return from inside the branch: with that return, the
    // compiler held the lookups' values from one slice to the next, through the march (a GCN register granule at
    // default features, SSILVB and HBIL alike)
    float3 L = gradient;
    [branch] if (SSILVB_AmbientSource == 2 && q.z >= a.zMin)
        L = SSILVB_FetchRadiance(saturate(q.xy / q.z + 0.5), 5.0);
    return L;
}
#endif

#include "SSILVB/Slices.fxh"
#include "SSILVB/Thickness.fxh" // the DepthThickness pass's estimate (SSILVB/Bitmask.fxh includes it too)

// View-space position at integer pixel `p`; z = 0 outside the screen (SSILVB_SideError reads that as "no tap").
float3 SSILVB_PositionAt(int2 p, float2 tanHalfFov)
{
    if (p.x < 0 || p.y < 0 || p.x >= BUFFER_WIDTH || p.y >= BUFFER_HEIGHT)
        return 0.0;
    float2 uv = SSILVB_PixelUV(p);
    return SSILVB_ViewPosition(uv, SSILVB_FetchViewZ(uv, 0.0), tanHalfFov);
}

int3 SSILVB_QualitySetting()
{
    return SSILVB_Quality >= 4 ? int3(SSILVB_CustomSlices, SSILVB_CustomSteps, SSILVB_CustomFarSteps)
                               : SSILVB_QUALITY[clamp(SSILVB_Quality, 0, 3)];
}

// =============================================================================================================
// 5. Pixel shaders
// =============================================================================================================

// ViewDepth: the game's depth as view-space z (sky and invalid depth at the far plane).
float PS_ViewDepth(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    float raw = tex2Dlod(sSSILVB_DepthTex, float4(SSILVB_DepthUV(uv), 0.0, 0.0)).x;
    return SSILVB_ViewZ(SSILVB_SanitizedLinearDepth(raw), SSILVB_NearPlane);
}

#if _SSILVB_THICKNESS_PASS
// DepthThickness: view z again, beside each pixel's thickness: its surface's extent across the screen, where that
// is under the growing model's max(Thickness, growth z) (SSILVB/Thickness.fxh).
float2 PS_DepthThickness(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    float z = SSILVB_FetchViewZ(uv, 0.0);
    float cap = SSILVB_BackCap(SSILVB_Thickness, z);
    if (SSILVB_IsSky(z, SSILVB_NearPlane))
        return float2(z, cap);
    float2 tanHalfFov = SSILVB_CameraTanHalfFov();
    float focalPx = 0.5 * BUFFER_HEIGHT / tanHalfFov.y;
    float width;
    float t = SSILVB_SurfaceThickness(uv, z, SSILVB_FetchNormal(uv), cap, focalPx, tanHalfFov, SSILVB_PixelSize,
                                      SSILVB_Thickness, width);
#if SSILVB_THICKNESS_WIDE_SIGN
    t = width < cap ? t : -t; // wider than the cap: negative (SSILVB/Settings.fxh)
#endif
    return float2(z, t);
}
#endif

// Normals: view-space normals reconstructed from ViewDepth.
float4 PS_Normals(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    float2 tanHalfFov = SSILVB_CameraTanHalfFov();
    int2 p = int2(vpos.xy);
    float3 c = SSILVB_PositionAt(p, tanHalfFov);
    float3 n = SSILVB_NormalFromTaps(c,
        SSILVB_PositionAt(p + int2(-1, 0), tanHalfFov), SSILVB_PositionAt(p + int2(-2, 0), tanHalfFov),
        SSILVB_PositionAt(p + int2( 1, 0), tanHalfFov), SSILVB_PositionAt(p + int2( 2, 0), tanHalfFov),
        SSILVB_PositionAt(p + int2(0, -1), tanHalfFov), SSILVB_PositionAt(p + int2(0, -2), tanHalfFov),
        SSILVB_PositionAt(p + int2(0,  1), tanHalfFov), SSILVB_PositionAt(p + int2(0,  2), tanHalfFov));
    return float4(n, 1.0);
}

#if SSILVB_FEATURES >= 1
// Radiance: the frame in linear light (mips are generated after the pass).
#if SSILVB_FEATURES >= 1
// The quantile table (SSILVB_FetchQuantiles): 64 x 2 texels, once per frame.
float4 PS_Quantiles(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    SSILVB_Slice s = SSILVB_SliceOfAngle((vpos.x / float(SSILVB_QUANTILE_TABLE_SIZE) - 0.5) * SSILVB_PI);
    float4 t = float4(SSILVB_CosineAngle(s, 0.125), SSILVB_CosineAngle(s, 0.375), SSILVB_CosineAngle(s, 0.625),
                      SSILVB_CosineAngle(s, 0.875));
    return vpos.y < 1.0 ? cos(t) : sin(t);
}
#endif

float4 PS_Radiance(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    return float4(SSILVB_ToLinear(SSILVB_Sanitize(tex2Dlod(sSSILVB_ColorTex, float4(uv, 0.0, 0.0)).rgb)), 1.0);
}
#endif

// The frame colour (linear, sanitised) and whether it is sky, at the tap (x, y) of 4 x 4 of a Levels texel.
float3 SSILVB_LevelsTapColor(float2 texel, int x, int y, out bool sky)
{
    float2 tuv = (floor(texel) + (float2(x, y) + 0.5) * 0.25) / float2(64.0, 32.0);
    sky = SSILVB_IsSky(SSILVB_FetchViewZ(tuv, 0.0), SSILVB_NearPlane);
    return SSILVB_ToLinear(SSILVB_Sanitize(tex2Dlod(sSSILVB_ColorTex, float4(tuv, 0.0, 0.0)).rgb));
}

// Levels: statistics of the frame for the accurate composite (SSILVB/Composite.fxh), 4 x 4 taps per texel.
void PS_Levels(float4 vpos : SV_Position, float2 uv : TEXCOORD0, out float4 levels : SV_Target0,
               out float4 cdf0 : SV_Target1, out float4 cdf1 : SV_Target2, out float4 cdf2 : SV_Target3)
{
    levels = 0.0; cdf0 = 0.0; cdf1 = 0.0; cdf2 = 0.0;
    [unroll] for (int y = 0; y < 4; y++)
    [unroll] for (int x = 0; x < 4; x++)
    {
        bool sky;
        float3 c = SSILVB_LevelsTapColor(vpos.xy, x, y, sky);
        SSILVB_LevelsTap(c, sky, levels, cdf0, cdf1, cdf2);
    }
    levels /= 16.0; cdf0 /= 16.0; cdf1 /= 16.0; cdf2 /= 16.0;
}

// LevelsFine: the octave of the darkest surfaces' percentile, in eighths (SSILVB/Composite.fxh).
void PS_LevelsFine(float4 vpos : SV_Position, float2 uv : TEXCOORD0, out float4 fine0 : SV_Target0,
                   out float4 fine1 : SV_Target1)
{
    int octave = SSILVB_DarkOctave(tex2Dlod(sSSILVB_LevelsTex, float4(0.5, 0.5, 0.0, 6.0)),
        tex2Dlod(sSSILVB_LevelsCdf0Tex, float4(0.5, 0.5, 0.0, 6.0)), tex2Dlod(sSSILVB_LevelsCdf1Tex, float4(0.5, 0.5, 0.0, 6.0)),
        tex2Dlod(sSSILVB_LevelsCdf2Tex, float4(0.5, 0.5, 0.0, 6.0)));
    fine0 = 0.0; fine1 = 0.0;
    [unroll] for (int y = 0; y < 4; y++)
    [unroll] for (int x = 0; x < 4; x++)
    {
        bool sky;
        float3 c = SSILVB_LevelsTapColor(vpos.xy, x, y, sky);
        SSILVB_LevelsFineTap(c, sky, octave, fine0, fine1);
    }
    fine0 /= 16.0; fine1 /= 16.0;
}

// Debug view 1: grey, logarithmic from the near plane (black) to the far plane (white).
float SSILVB_DepthGrey(float z)
{
    return log2(max(z / SSILVB_NearPlane, 1.0)) / log2(RESHADE_DEPTH_LINEARIZATION_FAR_PLANE);
}

// Debug view 12: whether this pixel lies on a line of the view-space grid one metre apart: a line a pixel wide
// wherever a view-space coordinate crosses a whole metre. A coordinate that barely changes across the pixel (z
// on a wall facing the camera: its crossings would be depth noise) or changes by more than a quarter metre per
// pixel (lines denser than one in four pixels) draws none; nor does the sky.
bool SSILVB_MetricGrid(float2 uv, float z)
{
    if (SSILVB_IsSky(z, SSILVB_NearPlane))
        return false;
    float3 p = SSILVB_ViewPosition(uv, z, SSILVB_CameraTanHalfFov());
    float3 w = fwidth(p);
    float3 d = abs(frac(p + 0.5) - 0.5) / max(w, 1e-6);
    bool3 drawn = w > 1e-3 * z && w < 0.25;
    return (drawn.x && d.x < 0.5) || (drawn.y && d.y < 0.5) || (drawn.z && d.z < 0.5);
}

// How much of the effect a pixel at view depth z gets: none nearer than SSILVB_NearExclude, all out to
// SSILVB_FadeStart, none from SSILVB_FadeEnd on (0: no fade). Pixels that get none are skipped like the sky.
float SSILVB_Applied(float z)
{
    if (z < SSILVB_NearExclude)
        return 0.0;
    if (SSILVB_FadeEnd <= 0.0)
        return 1.0;
    return saturate((SSILVB_FadeEnd - z) / max(SSILVB_FadeEnd - SSILVB_FadeStart, 1e-6));
}

// Slices: noisy AO, directional ambient, indirect light (and specular) at slice resolution.
void PS_Slices(float4 vpos : SV_Position, float2 texcoord : TEXCOORD0, out float4 slices : SV_Target0,
               out float4 ambient : SV_Target1
#if SSILVB_DEBUG
               , out float4 debug : SV_Target2, out float4 skips : SV_Target3
#endif
               )
{
    int2 p = int2(vpos.xy) * _SSILVB_SLICE_SCALE; // at half resolution: the top-left pixel of each 2 x 2
    float2 uv = SSILVB_PixelUV(p);
    float z = SSILVB_FetchViewZ(uv, 0.0);
    SSILVB_Lighting L = SSILVB_Unoccluded();
    bool sky = SSILVB_IsSky(z, SSILVB_NearPlane);
#if _SSILVB_SKIP_SKY
    if (!sky && SSILVB_Applied(z) > 0.0)
#else
    if (SSILVB_Applied(z) > 0.0)
#endif
    {
        SSILVB_Params prm;
        int3 q = SSILVB_QualitySetting();
        prm.slices = q.x;
        prm.steps = q.y;
        prm.farSteps = q.z;
        prm.radius = SSILVB_Radius;
        prm.giRadius = SSILVB_IndirectRadius;
        prm.thickness = SSILVB_Thickness;
        prm.continuity = SSILVB_Continuity;
        prm.power = SSILVB_StepPower;
        prm.tanHalfFov = SSILVB_CameraTanHalfFov();
        prm.focalPx = 0.5 * BUFFER_HEIGHT / prm.tanHalfFov.y;
        prm.pixelSize = SSILVB_PixelSize;
        prm.nearPlane = SSILVB_NearPlane;
        prm.roughness = SSILVB_Roughness;
        prm.frame = 0; // static noise: without temporal accumulation, moving noise only flickers
        float3 P = SSILVB_ViewPosition(uv, z, prm.tanHalfFov);
        L = SSILVB_IntegrateSlices(uv, float2(p), P, SSILVB_FetchNormal(uv), prm);
    }
    slices = float4(L.indirect, L.ao);
    // Directional ambient as a per-channel occlusion ratio; with a constant source it equals the AO.
    ambient = float4(L.ambient / max(L.ambientOpen, 1e-6), dot(L.specular, float3(0.2126, 0.7152, 0.0722)));
#if SSILVB_FEATURES < 1
    ambient.rgb = L.ao;
#endif
#if SSILVB_DEBUG
    debug = L.debug;
    skips = L.skips;
  #if _SSILVB_SKIP_SKY
    skips.x = sky ? 1.0 : 0.0;
  #endif
#endif
}

// Indirect light over a wider kernel than the rest: _SSILVB_WIDE_TAPS slice texels each side, along rows here and
// along columns in PS_Denoised (separable: 2 x 19 taps where a square kernel took 361), Gaussian in pixels
// (_SSILVB_WIDE_SIGMA), edge-aware as the 5 x 5 kernel. It varies slowly over a surface, and the few far
// steps that find a lit surface leave it speckled: under the 5 x 5 kernel alone the speckles became a woven
// pattern a few pixels wide in the frame (README, "Noise"). AO and directional ambient keep the 5 x 5 kernel,
// whose contact shadows a wider one would blur.
// The weight of the tap `k` slice texels away, at slice texel t, for a pixel at view depth z with normal n: 0 on sky.
float SSILVB_WideWeight(float z, float3 n, int2 t, int k)
{
    float2 tuv = SSILVB_PixelUV(t * _SSILVB_SLICE_SCALE);
    float tz = SSILVB_FetchViewZ(tuv, 0.0);
    // Sky taps never count: what the slice pass left there depends on whether it skipped the sky, and at the
    // horizon their depth weight is small, not 0.
    float px = float(k * _SSILVB_SLICE_SCALE);
    return SSILVB_IsSky(tz, SSILVB_NearPlane) ? 0.0
         : SSILVB_EdgeWeight(z, n, tz, SSILVB_FetchNormal(tuv))
           * exp(-px * px / (2.0 * _SSILVB_WIDE_SIGMA * _SSILVB_WIDE_SIGMA));
}

#if _SSILVB_WIDE
float4 PS_IndirectRows(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    int2 t = int2(vpos.xy);
    float2 puv = SSILVB_PixelUV(t * _SSILVB_SLICE_SCALE);
    float z = SSILVB_FetchViewZ(puv, 0.0);
    if (SSILVB_IsSky(z, SSILVB_NearPlane))
        return 0.0; // no weight: no column reads a sky row (SSILVB_WideWeight)
    float2 size = float2(_SSILVB_SLICE_WIDTH, _SSILVB_SLICE_HEIGHT);
    float3 n = SSILVB_FetchNormal(puv);
    float3 sum = 0.0;
    float sumW = 0.0;
    [unroll] for (int k = -_SSILVB_WIDE_TAPS; k <= _SSILVB_WIDE_TAPS; k++)
    {
        int2 tap = int2(clamp(t.x + k, 0, _SSILVB_SLICE_WIDTH - 1), t.y);
        float w = SSILVB_WideWeight(z, n, tap, k);
        sum += w * tex2Dlod(sSSILVB_SlicesTex, float4((float2(tap) + 0.5) / size, 0.0, 0.0)).rgb;
        sumW += w;
    }
    // The tap k = 0 is this texel's own pixel (weight 1 for a unit normal; the max guards a degenerate one). The
    // row's weight goes with it: the columns weight each row by how much of it lay on the surface.
    return float4(sum / max(sumW, 1e-4), sumW);
}
#endif

// Denoised: an edge-aware spatial filter guided by depth and normals, at full resolution (and the
// depth-aware upsample of a half-resolution slice pass); indirect light over the wider kernel.
void PS_Denoised(float4 vpos : SV_Position, float2 uv : TEXCOORD0, out float4 slices : SV_Target0,
                 out float4 ambient : SV_Target1)
{
    int2 p = int2(vpos.xy);
    float z = SSILVB_FetchViewZ(uv, 0.0);
    slices = float4(0.0, 0.0, 0.0, 1.0);
    ambient = float4(1.0, 1.0, 1.0, 0.0);
    if (SSILVB_IsSky(z, SSILVB_NearPlane))
        return;
    float3 n = SSILVB_FetchNormal(uv);
    int2 base = p / _SSILVB_SLICE_SCALE;
    const int r = 2 / _SSILVB_SLICE_SCALE; // 5 x 5 at full resolution, 3 x 3 slice texels at half
    // The taps' Gaussian: sigma 2 px at full resolution (sigma 1.4 px left the noise's stripes; README, "Noise"),
    // 1.4 slice texels at half.
    const float falloff = _SSILVB_SLICE_SCALE == 1 ? 0.125 : 0.25;
    float4 sumS = 0.0, sumA = 0.0;
    float sumW = 0.0;
    float bestW = -1.0;
    float4 nearS = 0.0, nearA = 0.0;
    [unroll] for (int dy = -r; dy <= r; dy++)
    [unroll] for (int dx = -r; dx <= r; dx++)
    {
        int2 t = clamp(base + int2(dx, dy), 0, int2(_SSILVB_SLICE_WIDTH, _SSILVB_SLICE_HEIGHT) - 1);
        float2 tuv = SSILVB_PixelUV(t * _SSILVB_SLICE_SCALE);
        float w = SSILVB_EdgeWeight(z, n, SSILVB_FetchViewZ(tuv, 0.0), SSILVB_FetchNormal(tuv))
                * exp(-falloff * float(dx * dx + dy * dy));
        float2 suv = (float2(t) + 0.5) / float2(_SSILVB_SLICE_WIDTH, _SSILVB_SLICE_HEIGHT);
        float4 s = tex2Dlod(sSSILVB_SlicesTex, float4(suv, 0.0, 0.0));
        float4 a = tex2Dlod(sSSILVB_SlicesAmbientTex, float4(suv, 0.0, 0.0));
        sumS += w * s;
        sumA += w * a;
        sumW += w;
        if (w > bestW) { bestW = w; nearS = s; nearA = a; }
    }
    slices = sumW > 1e-4 ? sumS / sumW : nearS;
    ambient = sumW > 1e-4 ? sumA / sumW : nearA;
#if _SSILVB_WIDE
    float3 wideS = 0.0;
    float wideW = 0.0;
    [unroll] for (int k = -_SSILVB_WIDE_TAPS; k <= _SSILVB_WIDE_TAPS; k++)
    {
        int2 tap = int2(clamp(base.x, 0, _SSILVB_SLICE_WIDTH - 1), clamp(base.y + k, 0, _SSILVB_SLICE_HEIGHT - 1));
        float4 row = tex2Dlod(sSSILVB_IndirectRowsTex,
                              float4((float2(tap) + 0.5) / float2(_SSILVB_SLICE_WIDTH, _SSILVB_SLICE_HEIGHT), 0.0, 0.0));
        float w = SSILVB_WideWeight(z, n, tap, k) * row.a;
        wideS += w * row.rgb;
        wideW += w;
    }
    if (wideW > 1e-4)
        slices.rgb = wideS / wideW;
#endif
}

// Output: the game's frame with (directional) occlusion applied and the bounce added; or a debug view.
float4 PS_Output(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    float4 color = tex2Dlod(sSSILVB_ColorTex, float4(uv, 0.0, 0.0));
    color.rgb = SSILVB_Sanitize(color.rgb);
    color.a = (abs(color.a) < 65504.0) ? color.a : 1.0;
    float z = SSILVB_FetchViewZ(uv, 0.0);
    float4 lit = tex2Dlod(sSSILVB_DenoisedTex, float4(uv, 0.0, 0.0));       // indirect rgb, AO
    float4 amb = tex2Dlod(sSSILVB_DenoisedAmbientTex, float4(uv, 0.0, 0.0)); // ambient ratio rgb, specular
    if (SSILVB_DebugView == 1)
        return float4(SSILVB_DepthGrey(z).xxx, 1.0);
    if (SSILVB_DebugView == 11)
        return float4(lerp(color.rgb, SSILVB_DepthGrey(z), 0.5), 1.0);
    if (SSILVB_DebugView == 12)
        return float4(SSILVB_MetricGrid(uv, z) ? float3(1.0, 0.9, 0.0) : color.rgb * 0.5, 1.0);
    if (SSILVB_DebugView == 13)
    {
#if _SSILVB_THICKNESS_PASS
        float thick = abs(SSILVB_FetchDepthThickness(uv, 0.0).y) / SSILVB_BackCap(SSILVB_Thickness, z);
        return float4(thick.xxx, 1.0);
#else
        return float4(1.0, 0.0, 1.0, 1.0); // magenta: compile with _SSILVB_THICKNESS_MODEL 2
#endif
    }
    if (SSILVB_DebugView == 2)
    {
        float3 n = SSILVB_FetchNormal(uv);
        return float4(float3(n.x, n.y, -n.z) * 0.5 + 0.5, 1.0);
    }
    if (SSILVB_DebugView == 3)
        return float4(lit.aaa, 1.0);
    if (SSILVB_DebugView == 4)
        return float4(amb.rgb, 1.0);
    if (SSILVB_DebugView == 5)
        return float4(SSILVB_FromLinear(lit.rgb * SSILVB_IndirectStrength), 1.0);
    if (SSILVB_DebugView == 6)
        return float4(SSILVB_FromLinear(amb.aaa * SSILVB_SpecularStrength), 1.0);
    if (SSILVB_DebugView == 7)
    {
#if SSILVB_DEBUG
        return float4(tex2Dlod(sSSILVB_SlicesDebugTex, float4(uv, 0.0, 0.0)).aaa, 1.0);
#else
        return float4((1.0 - lit.a).xxx, 1.0);
#endif
    }
    if (SSILVB_DebugView == 8)
    {
#if SSILVB_DEBUG
        float4 d = tex2Dlod(sSSILVB_SlicesDebugTex, float4(uv, 0.0, 0.0));
        return float4(d.y, d.x, d.x, 1.0); // cyan: rejected; red: occlusion only; dark: contributing
#else
        return float4(1.0, 0.0, 1.0, 1.0); // magenta: compile with SSILVB_DEBUG 1
#endif
    }
    float3 lin = SSILVB_ToLinear(color.rgb);
    // The ambient levels of this frame (the same for every pixel: the Levels pass's top mip).
    float2 level = SSILVB_AmbientLevels(tex2Dlod(sSSILVB_LevelsTex, float4(0.5, 0.5, 0.0, 6.0)),
        tex2Dlod(sSSILVB_LevelsCdf0Tex, float4(0.5, 0.5, 0.0, 6.0)), tex2Dlod(sSSILVB_LevelsCdf1Tex, float4(0.5, 0.5, 0.0, 6.0)),
        tex2Dlod(sSSILVB_LevelsCdf2Tex, float4(0.5, 0.5, 0.0, 6.0)), tex2Dlod(sSSILVB_LevelsFineTex, float4(0.5, 0.5, 0.0, 6.0)),
        tex2Dlod(sSSILVB_LevelsFine1Tex, float4(0.5, 0.5, 0.0, 6.0)), SSILVB_Albedo, SSILVB_AmbientLevelSource);
    if (SSILVB_AmbientLevelSource == 3)
        level = SSILVB_AmbientLevel;
    float3 share = SSILVB_AmbientShare(lin, level.x);
    float3 albedo = SSILVB_AlbedoEstimate(lin, level.y, SSILVB_Albedo);
    if (SSILVB_DebugView == 9)
        return float4(SSILVB_FromLinear(SSILVB_IsSky(z, SSILVB_NearPlane) ? 0.0 : share), 1.0);
    if (SSILVB_DebugView == 10)
        return float4(SSILVB_FromLinear(SSILVB_IsSky(z, SSILVB_NearPlane) ? 0.0 : albedo), 1.0);
    float applied = SSILVB_Applied(z);
    if (SSILVB_IsSky(z, SSILVB_NearPlane) || applied <= 0.0)
        return color;
#if SSILVB_FEATURES >= 2
    float3 indirect = lit.rgb;
#else
    float3 indirect = 0.0;
#endif
    // Accurate: the occluded directions trade the ambient share for the light found there (less what the
    // game's own AO already took). Classic: the frame times the AO (within the occlusion radius, the darkening
    // users tune), plus a bounce in the frame's own colour.
    float3 outLin = SSILVB_Composite == 1
        ? SSILVB_CompositeClassic(lin, lit.aaa, indirect, SSILVB_AOStrength, SSILVB_IndirectStrength)
        : SSILVB_CompositeAccurate(lin, amb.rgb, share, albedo, indirect, SSILVB_AOStrength * (1.0 - SSILVB_GameAO),
                                   SSILVB_IndirectStrength);
#if SSILVB_FEATURES >= 3
    outLin += SSILVB_SpecularStrength * amb.a;
#endif
    if (applied < 1.0)
        outLin = lerp(lin, outLin, applied);
    return float4(SSILVB_FromLinear(outLin), color.a);
}

// =============================================================================================================
// 6. Technique
// =============================================================================================================

technique _SSILVB_TECHNIQUE <
    ui_label = "SSILVB";
    ui_tooltip = "Screen-space indirect lighting with a visibility bitmask (Therrien, Levesque, Gilet 2023).";
>
{
    pass ViewDepth { VertexShader = SSILVB_VS; PixelShader = PS_ViewDepth; RenderTarget = _SSILVB_TEX(_ViewDepthTex); }
    pass Normals   { VertexShader = SSILVB_VS; PixelShader = PS_Normals;   RenderTarget = _SSILVB_TEX(_NormalsTex); }
#if _SSILVB_THICKNESS_PASS
    pass DepthThickness { VertexShader = SSILVB_VS; PixelShader = PS_DepthThickness; RenderTarget = _SSILVB_TEX(_DepthThicknessTex); }
#endif
#if SSILVB_FEATURES >= 1
    pass Radiance  { VertexShader = SSILVB_VS; PixelShader = PS_Radiance;  RenderTarget = _SSILVB_TEX(_RadianceTex); }
    pass Quantiles { VertexShader = SSILVB_VS; PixelShader = PS_Quantiles; RenderTarget = _SSILVB_TEX(_QuantilesTex); }
#endif
    pass Levels    { VertexShader = SSILVB_VS; PixelShader = PS_Levels;
                     RenderTarget0 = _SSILVB_TEX(_LevelsTex); RenderTarget1 = _SSILVB_TEX(_LevelsCdf0Tex);
                     RenderTarget2 = _SSILVB_TEX(_LevelsCdf1Tex); RenderTarget3 = _SSILVB_TEX(_LevelsCdf2Tex); }
    pass LevelsFine { VertexShader = SSILVB_VS; PixelShader = PS_LevelsFine;
                      RenderTarget0 = _SSILVB_TEX(_LevelsFineTex); RenderTarget1 = _SSILVB_TEX(_LevelsFine1Tex); }
    pass Slices
    {
        VertexShader = SSILVB_VS; PixelShader = PS_Slices;
        RenderTarget0 = _SSILVB_TEX(_SlicesTex); RenderTarget1 = _SSILVB_TEX(_SlicesAmbientTex);
#if SSILVB_DEBUG
        RenderTarget2 = _SSILVB_TEX(_SlicesDebugTex); RenderTarget3 = _SSILVB_TEX(_SlicesSkipsTex);
#endif
    }
#if _SSILVB_WIDE
    pass IndirectRows { VertexShader = SSILVB_VS; PixelShader = PS_IndirectRows; RenderTarget = _SSILVB_TEX(_IndirectRowsTex); }
#endif
    pass Denoised
    {
        VertexShader = SSILVB_VS; PixelShader = PS_Denoised;
        RenderTarget0 = _SSILVB_TEX(_DenoisedTex); RenderTarget1 = _SSILVB_TEX(_DenoisedAmbientTex);
    }
    pass Output    { VertexShader = SSILVB_VS; PixelShader = PS_Output; }
}
