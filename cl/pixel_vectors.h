// SPDX-License-Identifier: Apache-2.0
// Whole-vector access to rows of pixels for clang-based compilers (PoCL): the kernels' 16-pixel
// paths read and write through these types because PoCL splits vloadN / vstoreN of uchar and
// ushort into single elements, while a plain load or store of an unaligned clang vector is one
// instruction. A .cl file includes it as #include "pixel_vectors.h" (pasted by the embedder,
// like matching_cost.h) and uses it only under defined(__clang__).
#ifndef OPENCV_DT_PIXEL_VECTORS_H
#define OPENCV_DT_PIXEL_VECTORS_H

#if defined(__clang__)
typedef uchar u8x16_u __attribute__((ext_vector_type(16), aligned(1)));
typedef uchar u8x48_u __attribute__((ext_vector_type(48), aligned(1)));
typedef ushort u16x16_u __attribute__((ext_vector_type(16), aligned(2)));
typedef ulong u64x16_u __attribute__((ext_vector_type(16), aligned(8)));
typedef float f32x16_u __attribute__((ext_vector_type(16), aligned(4)));
typedef int i32x16 __attribute__((ext_vector_type(16)));
typedef uint u32x16 __attribute__((ext_vector_type(16)));

// Channel c (a constant, 0..2) of 16 interleaved 3-channel pixels `raw` (u8x48_u), as 16 values
// of vector type T.
#define CHANNEL_OF_16(raw, c, T)                                                                   \
    __builtin_convertvector(                                                                       \
        __builtin_shufflevector(raw, raw, c, c + 3, c + 6, c + 9, c + 12, c + 15, c + 18, c + 21,  \
                                c + 24, c + 27, c + 30, c + 33, c + 36, c + 39, c + 42, c + 45),   \
        T)
#endif

#endif
