// texkit/texkit.h: the whole public API of libtexkit in one include.
//
// Families (one folder each under texkit/):
// - core/: images and views, results and errors, the executor, wrap modes, filters, colour
// - mip/: mip chains, ripmaps, summed-area tables
// - sample/: the sampler (every lookup method), method selection, lookups
// - envmap/: lat-long, cube and probe environment maps
// - normal/: height -> normal maps, ambient occlusion
// - noise/: Perlin noise and fractal sums
// - io/: image readers and writers, KTX2/DDS containers, the atomic-write registry
// - jobs/: file-to-file jobs (read an input, call a family, write the output), batches
//
// Every file-to-file job is one call named make_<what>_file, declared in jobs/:
// make_mipmap_file (texture.h), make_ripmap_file and make_sat_file (texture_files.h),
// make_normal_map_file and make_ambient_occlusion_file (normal_files.h), make_noise_file
// (noise_file.h), make_envmap_file (conversions, envmap_io.h),
// make_prefiltered_envmap_file and make_brdf_lut_file (envmap_prefilter.h).
#pragma once

#include "texkit/core/color.h"
#include "texkit/core/exec.h"
#include "texkit/core/filter.h"
#include "texkit/core/image.h"
#include "texkit/core/pixel_stats.h"
#include "texkit/core/result.h"
#include "texkit/core/wrap.h"
#include "texkit/envmap/envmap.h"
#include "texkit/envmap/prefilter.h"
#include "texkit/io/containers.h"
#include "texkit/io/interrupt.h"
#include "texkit/io/io.h"
#include "texkit/io/texture_output.h"
#include "texkit/jobs/batch.h"
#include "texkit/jobs/envmap_io.h"
#include "texkit/jobs/envmap_prefilter.h"
#include "texkit/jobs/input.h"
#include "texkit/jobs/noise_file.h"
#include "texkit/jobs/normal_files.h"
#include "texkit/jobs/texture.h"
#include "texkit/jobs/texture_files.h"
#include "texkit/mip/mipmap.h"
#include "texkit/mip/ripmap.h"
#include "texkit/mip/sat.h"
#include "texkit/noise/noise.h"
#include "texkit/normal/ambient_occlusion.h"
#include "texkit/normal/normalmap.h"
#include "texkit/sample/lookup.h"
#include "texkit/sample/method_select.h"
#include "texkit/sample/sampler.h"
#include "texkit/version.h"
