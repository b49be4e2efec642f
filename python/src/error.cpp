// SPDX-License-Identifier: Apache-2.0
#include "error.hpp"

#include <opencv2/core.hpp>

namespace opencv_dt_python {

namespace py = pybind11;

namespace {

// Created once per process with the module and never freed: the translator may run until exit.
PyObject* errorType = nullptr;

const char* const kErrorDoc =
    "Raised for the library's errors (C++ cv::Exception): a parameter out of range, images that "
    "do not match, a weights file that cannot be read. str() is OpenCV's message; the attributes "
    "code, err (the library's message alone), func, file and line are those of cv2.error.";

void raise(const cv::Exception& e)
{
    py::object error = py::reinterpret_borrow<py::object>(errorType)(e.what());
    error.attr("code") = e.code;
    error.attr("err") = e.err;
    error.attr("func") = e.func;
    error.attr("file") = e.file;
    error.attr("line") = e.line;
    PyErr_SetObject(errorType, error.ptr());
}

}  // namespace

void registerErrorType(py::module_& m)
{
    errorType =
        PyErr_NewExceptionWithDoc("opencv_dt.error", kErrorDoc, PyExc_RuntimeError, nullptr);
    if (!errorType) throw py::error_already_set();
    m.attr("error") = py::handle(errorType);
    py::register_exception_translator([](std::exception_ptr p) {
        try
        {
            if (p) std::rethrow_exception(p);
        }
        catch (const cv::Exception& e)
        {
            raise(e);
        }
    });
}

}  // namespace opencv_dt_python
