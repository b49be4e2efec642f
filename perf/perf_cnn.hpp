// SPDX-License-Identifier: Apache-2.0
// The edge-CNN rows of opencv_dt_perf (perf_cnn.cpp): the 3x3 convolutions of the paper-sized
// network with each OpenCL kernel and the C++ reference, and the whole network per view.
#ifndef OPENCV_DT_PERF_CNN_HPP
#define OPENCV_DT_PERF_CNN_HPP

#include <string>

/** Registers Conv3x3_{Tiled,Vector,Cpp} (the 13 3x3 convolutions of the paper network for one
640x480 view) and EdgeCnn_{UMat,Mat}/640x480 plus EdgeCnn_UMat/640x960 (two views stacked: the
work of a batch of two with one set of launches). `weights`: the model file of the _CNN rows.
`tiny`: small sizes, one iteration each (smoke run). */
void registerCnnBenchmarks(const std::string& weights, bool tiny);

#endif
