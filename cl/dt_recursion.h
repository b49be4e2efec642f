// SPDX-License-Identifier: Apache-2.0
// The domain transform's recursion, shared by the kernel files that aggregate
// (domain_transform.cl, dt_fused.cl) so that every pass of both steps its cells alike: a cell
// `cur` linked to its neighbour's result `prev` by the edge weight w in [0, 1] becomes
// cur + w * (prev - cur) = (1 - w) cur + w prev, written so that w = 0 keeps the cell and a
// constant input stays constant exactly, and so that with contraction off it rounds the same on
// every device and in the C++ reference (dtStep in src/stages/domain_transform.cpp). A .cl file
// includes it as #include "dt_recursion.h" (pasted by the embedder, like matching_cost.h).
//
// Set by the including file before the #include (not a host option):
//   DT_CELLS   the type of the cells: float or a float vector (dt_fused.cl's floatV)
//                                                                             default float
#ifndef OPENCV_DT_DT_RECURSION_H
#define OPENCV_DT_DT_RECURSION_H

#ifndef DT_CELLS
#define DT_CELLS float
#endif

inline DT_CELLS dt_step(DT_CELLS cur, float w, DT_CELLS prev)
{
    return cur + w * (prev - cur);
}

#endif
