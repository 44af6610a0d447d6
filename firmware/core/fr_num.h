/* fr_num.h - selects the number profile's kernel at compile time
 * (-DFR_PROFILE=FR_NUM_FX32 and so on; fr_config.h). One core source: the
 * kernels differ only in arithmetic, fr_render.c holds everything else. */
#ifndef FR_NUM_H
#define FR_NUM_H

#include "fr_config.h"

#if FR_PROFILE == FR_NUM_FX64
#include "fr_num_fx64.h"
#elif FR_PROFILE == FR_NUM_FX32
#include "fr_num_fx32.h"
#elif FR_PROFILE == FR_NUM_F32
#include "fr_num_f32.h"
#else
#error "FR_PROFILE must be FR_NUM_FX64, FR_NUM_FX32 or FR_NUM_F32"
#endif

#endif
