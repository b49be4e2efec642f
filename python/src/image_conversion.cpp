// SPDX-License-Identifier: Apache-2.0
#include "image_conversion.hpp"

#include <climits>
#include <memory>
#include <new>
#include <string>

namespace opencv_dt_python {

namespace {

std::string shapeOf(const py::array& a)
{
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string typeNameOf(const py::handle& obj)
{
    return py::str(py::type::handle_of(obj).attr("__name__"));
}

// The array as cv2.imread gives it: uint8, HxW or HxWx3 (HxWx1 is grey too), not empty.
void checkImage(const py::array& a, const char* what)
{
    if (!a.dtype().equal(py::dtype::of<uint8_t>()))
        throw py::type_error(cv::format("StereoDTMatcher.compute: the %s image has dtype %s; "
                                        "expected uint8 (8-bit images, as cv2.imread returns)",
                                        what, std::string(py::str(a.dtype())).c_str()));
    const bool planes = a.ndim() == 3 && (a.shape(2) == 1 || a.shape(2) == 3);
    if (a.ndim() != 2 && !planes)
    {
        const bool bgra = a.ndim() == 3 && a.shape(2) == 4;
        throw py::value_error(cv::format(
            "StereoDTMatcher.compute: the %s image has shape %s; expected HxW (grey) or HxWx3 "
            "(BGR)%s",
            what, shapeOf(a).c_str(),
            bgra ? "; convert BGRA with cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)" : ""));
    }
    if (a.size() == 0)
        throw py::value_error(cv::format("StereoDTMatcher.compute: the %s image is empty "
                                         "(shape %s)",
                                         what, shapeOf(a).c_str()));
    if (a.shape(0) > INT_MAX || a.shape(1) > INT_MAX)
        throw py::value_error(cv::format("StereoDTMatcher.compute: the %s image has shape %s; "
                                         "OpenCV images have at most %d rows and columns",
                                         what, shapeOf(a).c_str(), INT_MAX));
}

// True when each row is `cols * channels` consecutive bytes: a cv::Mat with a row step can view
// it (a C-contiguous array or a slice of one). Strides of dimensions of size 1 do not matter.
bool rowsAreContiguousPixels(const py::array& a, int channels)
{
    const bool pixels = a.shape(1) == 1 || a.strides(1) == channels;
    const bool planes = channels == 1 || a.strides(2) == 1;
    const bool rows = a.shape(0) == 1 || a.strides(0) >= a.shape(1) * channels;
    return pixels && planes && rows;
}

}  // namespace

InputImage toInputImage(const py::handle& image, const char* what)
{
    if (image.is_none())
        throw py::type_error(cv::format("StereoDTMatcher.compute: the %s image is None; expected "
                                        "a numpy.ndarray (cv2.imread returns None when it cannot "
                                        "read the file)",
                                        what));
    if (!py::isinstance<py::array>(image))
        throw py::type_error(cv::format("StereoDTMatcher.compute: the %s image is a %s; expected "
                                        "a numpy.ndarray of dtype uint8, HxW or HxWx3 (BGR), as "
                                        "cv2.imread returns",
                                        what, typeNameOf(image).c_str()));
    InputImage in;
    in.owner = py::reinterpret_borrow<py::array>(image);
    checkImage(in.owner, what);
    const int channels = in.owner.ndim() == 3 ? int(in.owner.shape(2)) : 1;
    if (!rowsAreContiguousPixels(in.owner, channels))
    {
        in.owner = py::array::ensure(in.owner, py::array::c_style);  // a contiguous copy
        if (!in.owner) throw std::bad_alloc();  // ensure() fails only when it cannot allocate
    }
    const int rows = int(in.owner.shape(0)), cols = int(in.owner.shape(1));
    const size_t step = rows == 1 ? size_t(cols) * channels : size_t(in.owner.strides(0));
    in.mat = cv::Mat(rows, cols, CV_8UC(channels), const_cast<void*>(in.owner.data()), step);
    return in;
}

int outputDepth(const py::handle& dtype)
{
    py::dtype d;
    try
    {
        d = py::dtype::from_args(py::reinterpret_borrow<py::object>(dtype));
    }
    catch (const py::error_already_set&)
    {
        throw py::type_error(cv::format("StereoDTMatcher.compute: dtype=%s is not a numpy dtype; "
                                        "expected numpy.int16 or numpy.float32",
                                        std::string(py::repr(dtype)).c_str()));
    }
    if (d.equal(py::dtype::of<int16_t>())) return CV_16S;
    if (d.equal(py::dtype::of<float>())) return CV_32F;
    throw py::value_error(cv::format("StereoDTMatcher.compute: dtype=%s; expected numpy.int16 "
                                     "(disparity * 16, like cv2.StereoSGBM) or numpy.float32 "
                                     "(disparity in pixels)",
                                     std::string(py::str(d)).c_str()));
}

py::array toArray(const cv::Mat& mat)
{
    CV_Assert(mat.type() == CV_16SC1 || mat.type() == CV_32FC1);
    std::unique_ptr<cv::Mat> held(new cv::Mat(mat));  // shares the pixels; freed with the array
    py::capsule owner(held.get(), [](void* p) { delete static_cast<cv::Mat*>(p); });
    cv::Mat* m = held.release();
    const py::dtype dtype =
        m->depth() == CV_16S ? py::dtype::of<int16_t>() : py::dtype::of<float>();
    return py::array(dtype, { py::ssize_t(m->rows), py::ssize_t(m->cols) },
                     { py::ssize_t(m->step[0]), py::ssize_t(m->elemSize()) }, m->data, owner);
}

}  // namespace opencv_dt_python
