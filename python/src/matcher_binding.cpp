// SPDX-License-Identifier: Apache-2.0
// opencv_dt.StereoDTMatcher: cv::dt::StereoDTMatcher for Python, shaped like cv2.StereoSGBM
// (create, compute, camelCase getters and setters). The docstrings are the header's.
#include "matcher_binding.hpp"

#include "header_doc.hpp"
#include "image_conversion.hpp"

#include <opencv_dt/stereo_dt_matcher.hpp>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace opencv_dt_python {

namespace {

using cv::dt::StereoDTMatcher;
namespace fs = std::filesystem;

/** The Python object: the C++ matcher. Every call runs without the GIL, so other Python threads
go on while compute() works; the C++ matcher itself serializes calls from threads that share it
(see the header's "Thread safety"). */
class Matcher
{
public:
    explicit Matcher(cv::Ptr<StereoDTMatcher> impl) : impl_(std::move(impl)) {}

    /** f(matcher) without the GIL; f must not touch Python objects. */
    template <class F> auto call(F f) -> decltype(f(std::declval<StereoDTMatcher&>()))
    {
        py::gil_scoped_release release;
        return f(*impl_);
    }

private:
    cv::Ptr<StereoDTMatcher> impl_;
};

using MatcherClass = py::class_<Matcher>;

// create() and load() read files (weights, parameters): without the GIL too.
template <class F> std::unique_ptr<Matcher> released(F make)
{
    py::gil_scoped_release release;
    return std::unique_ptr<Matcher>(new Matcher(make()));
}

const char* const kPythonIntro =
    R"doc(Python binding of cv::dt::StereoDTMatcher, a drop-in for cv2.StereoSGBM:

    matcher = opencv_dt.StereoDTMatcher_create(numDisparities=128)
    disparity = matcher.compute(left, right)                    # int16, disparity * 16
    pixels = matcher.compute(left, right, dtype=numpy.float32)  # float32, pixels

In Python the images are numpy uint8 arrays, HxW or HxWx3 (BGR), as cv2.imread returns them,
contiguous or not (slices); the result's type is compute()'s dtype argument; compute() releases
the GIL (calls on one matcher run one at a time); a cv::Exception is raised as opencv_dt.error.
ExecutionMode is the class constants EXEC_AUTO, EXEC_REFERENCE and EXEC_OPENCL.

The C++ documentation:

)doc";

const char* const kComputeDoc = R"doc(Computes the disparity of the left image (the reference).

Parameters:
    left, right: rectified images of equal size and type, numpy uint8 arrays HxW (grey) or
        HxWx3 (BGR), as cv2.imread returns them; slices and other non-contiguous arrays are
        accepted
    dtype: numpy.int16 (default): disparity * 16, like cv2.StereoSGBM.compute, pixels without a
        disparity get (minDisparity - 1) * 16; numpy.float32: disparity in pixels, pixels without
        one get minDisparity - 1

Returns: an HxW numpy array of that dtype.

Raises TypeError (not a uint8 ndarray, a bad dtype), ValueError (shape, empty, another dtype) or
opencv_dt.error (the library's checks: sizes or types that differ, numDisparities not smaller
than the width, ...). The GIL is released while the matcher works.)doc";

const char* const kSaveDoc =
    R"doc(Writes every parameter and the weights' name to a FileStorage file
(.yml, .xml or .json), as cv::Algorithm::save does; StereoDTMatcher.load() reads it back.
Weights given as bytes are not recorded (the file says classical weights).)doc";

const char* const kLoadDoc = R"doc(A matcher with the parameters of a file written by save() (or by
C++'s cv::Algorithm::save), read as cv::Algorithm::load<StereoDTMatcher> reads it. Raises
opencv_dt.error when the file cannot be read or holds a bad value.)doc";

std::string inheritedDoc(const char* verb, const char* parameter)
{
    return cv::format("%s %s, a parameter of cv::StereoMatcher; help(opencv_dt.StereoDTMatcher) "
                      "says what it means (\"Parameters inherited from cv::StereoMatcher\").",
                      verb, parameter);
}

// get<name>() and set<name>(<arg>), called on the C++ matcher without the GIL.
template <class T, class Base>
void defParameter(MatcherClass& cls, const std::string& name, const char* arg,
                  T (Base::*get)() const, void (Base::*set)(T), const std::string& getDoc,
                  const std::string& setDoc)
{
    cls.def(("get" + name).c_str(),
            [get](Matcher& self) {
                return self.call([get](StereoDTMatcher& m) { return (m.*get)(); });
            },
            getDoc.c_str());
    cls.def(("set" + name).c_str(),
            [set](Matcher& self, T value) {
                self.call([set, value](StereoDTMatcher& m) { (m.*set)(value); });
            },
            py::arg(arg), setDoc.c_str());
}

template <class T>
void defInherited(MatcherClass& cls, const char* name, const char* arg,
                  T (cv::StereoMatcher::*get)() const, void (cv::StereoMatcher::*set)(T))
{
    defParameter(cls, name, arg, get, set, inheritedDoc("The", arg), inheritedDoc("Sets", arg));
}

template <class T>
void defOwn(MatcherClass& cls, const char* name, const char* arg, T (StereoDTMatcher::*get)() const,
            void (StereoDTMatcher::*set)(T))
{
    defParameter(cls, name, arg, get, set, headerDoc(("get" + std::string(name)).c_str()),
                 headerDoc(("set" + std::string(name)).c_str()));
}

void defParameters(MatcherClass& cls)
{
    defInherited(cls, "MinDisparity", "minDisparity", &cv::StereoMatcher::getMinDisparity,
                 &cv::StereoMatcher::setMinDisparity);
    defInherited(cls, "NumDisparities", "numDisparities", &cv::StereoMatcher::getNumDisparities,
                 &cv::StereoMatcher::setNumDisparities);
    defInherited(cls, "BlockSize", "blockSize", &cv::StereoMatcher::getBlockSize,
                 &cv::StereoMatcher::setBlockSize);
    defInherited(cls, "SpeckleWindowSize", "speckleWindowSize",
                 &cv::StereoMatcher::getSpeckleWindowSize,
                 &cv::StereoMatcher::setSpeckleWindowSize);
    defInherited(cls, "SpeckleRange", "speckleRange", &cv::StereoMatcher::getSpeckleRange,
                 &cv::StereoMatcher::setSpeckleRange);
    defInherited(cls, "Disp12MaxDiff", "disp12MaxDiff", &cv::StereoMatcher::getDisp12MaxDiff,
                 &cv::StereoMatcher::setDisp12MaxDiff);
    defOwn(cls, "Alpha", "alpha", &StereoDTMatcher::getAlpha, &StereoDTMatcher::setAlpha);
    defOwn(cls, "SigmaSpatial", "sigmaSpatial", &StereoDTMatcher::getSigmaSpatial,
           &StereoDTMatcher::setSigmaSpatial);
    defOwn(cls, "SigmaColor", "sigmaColor", &StereoDTMatcher::getSigmaColor,
           &StereoDTMatcher::setSigmaColor);
    defOwn(cls, "DTIterations", "iterations", &StereoDTMatcher::getDTIterations,
           &StereoDTMatcher::setDTIterations);
    defOwn(cls, "MedianSize", "size", &StereoDTMatcher::getMedianSize,
           &StereoDTMatcher::setMedianSize);
    defOwn(cls, "Subpixel", "subpixel", &StereoDTMatcher::getSubpixel,
           &StereoDTMatcher::setSubpixel);
    defOwn(cls, "FillSmoothing", "smoothing", &StereoDTMatcher::getFillSmoothing,
           &StereoDTMatcher::setFillSmoothing);
    defOwn(cls, "FillSmoothingConfidence", "minConfidence",
           &StereoDTMatcher::getFillSmoothingConfidence,
           &StereoDTMatcher::setFillSmoothingConfidence);
    defOwn(cls, "ExecutionMode", "mode", &StereoDTMatcher::getExecutionMode,
           &StereoDTMatcher::setExecutionMode);
    defOwn(cls, "Profiling", "profiling", &StereoDTMatcher::getProfiling,
           &StereoDTMatcher::setProfiling);
    defOwn(cls, "ConfidenceEnabled", "enabled", &StereoDTMatcher::getConfidenceEnabled,
           &StereoDTMatcher::setConfidenceEnabled);
}

// Read-only reports of the last compute().
template <class R, class Base>
void defReport(MatcherClass& cls, const char* name, R (Base::*get)() const, const char* doc)
{
    cls.def(
        name,
        [get](Matcher& self) {
            return self.call([get](StereoDTMatcher& m) { return (m.*get)(); });
        },
        doc);
}

void defReports(MatcherClass& cls)
{
    defReport(cls, "getWeightsInfo", &StereoDTMatcher::getWeightsInfo, headerDoc("getWeightsInfo"));
    defReport(cls, "getDeviceInfo", &StereoDTMatcher::getDeviceInfo, headerDoc("getDeviceInfo"));
    defReport(cls, "getStageTimes", &StereoDTMatcher::getStageTimes, headerDoc("getStageTimes"));
    defReport(cls, "getStageDeviceTimes", &StereoDTMatcher::getStageDeviceTimes,
              headerDoc("getStageDeviceTimes"));
    defReport(cls, "getDeviceMemoryUsage", &StereoDTMatcher::getDeviceMemoryUsage,
              headerDoc("getDeviceMemoryUsage"));
    defReport(cls, "getDefaultName", &cv::Algorithm::getDefaultName,
              "The name save() writes and load() expects: \"StereoDTMatcher\" (cv::Algorithm).");
}

void defWeights(MatcherClass& cls)
{
    // Bytes first: a str or a path is no buffer, while the path caster would take bytes too.
    cls.def(
        "setWeights",
        [](Matcher& self, const py::buffer& weightsFileBytes) {
            const py::bytes copy =
                py::reinterpret_steal<py::bytes>(PyBytes_FromObject(weightsFileBytes.ptr()));
            if (!copy) throw py::error_already_set();
            const std::string s = copy;
            const std::vector<uchar> bytes(s.begin(), s.end());
            self.call([&bytes](StereoDTMatcher& m) { m.setWeights(bytes); });
        },
        py::arg("weightsFileBytes"), headerDoc("setWeights", 1));
    cls.def(
        "setWeights",
        [](Matcher& self, const fs::path& weightsFile) {
            self.call([&weightsFile](StereoDTMatcher& m) { m.setWeights(weightsFile.string()); });
        },
        py::arg("weightsFile"), headerDoc("setWeights", 0));
    cls.def_static("builtinWeights", &StereoDTMatcher::builtinWeights, headerDoc("builtinWeights"));
}

void defCreate(MatcherClass& cls)
{
    cls.def_static(
        "create",
        [](int numDisparities, int minDisparity, int blockSize) {
            return released(
                [=] { return StereoDTMatcher::create(numDisparities, minDisparity, blockSize); });
        },
        py::arg("numDisparities") = 128, py::arg("minDisparity") = 0, py::arg("blockSize") = 7,
        headerDoc("create", 0));
    cls.def_static(
        "create",
        [](int numDisparities, const fs::path& weightsFile) {
            return released(
                [&] { return StereoDTMatcher::create(numDisparities, weightsFile.string()); });
        },
        py::arg("numDisparities"), py::arg("weightsFile"), headerDoc("create", 1));
}

// cv::Algorithm::save() and load() with the failures raised: save() only logs a file it cannot
// open, and load() asserts "fs.isOpened()" or returns nothing for a file without a node.
void saveMatcher(const StereoDTMatcher& m, const std::string& path)
{
    const cv::Ptr<cv::FileStorage> fs = cv::makePtr<cv::FileStorage>(path, cv::FileStorage::WRITE);
    if (!fs->isOpened())
        CV_Error(cv::Error::StsError,
                 "StereoDTMatcher.save: cannot open '" + path + "' for writing");
    m.write(fs, m.getDefaultName());
    fs->release();
}

cv::Ptr<StereoDTMatcher> loadMatcher(const std::string& path)
{
    const cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened())
        CV_Error(cv::Error::StsError,
                 "StereoDTMatcher.load: cannot open '" + path + "' for reading");
    const cv::FileNode node = fs.getFirstTopLevelNode();
    if (node.empty())
        CV_Error(cv::Error::StsParseError, "StereoDTMatcher.load: '" + path + "' holds no matcher");
    return cv::Algorithm::read<StereoDTMatcher>(node);
}

void defPersistence(MatcherClass& cls)
{
    cls.def(
        "save",
        [](Matcher& self, const fs::path& path) {
            self.call([&path](StereoDTMatcher& m) { saveMatcher(m, path.string()); });
        },
        py::arg("path"), kSaveDoc);
    cls.def_static(
        "load",
        [](const fs::path& path) { return released([&] { return loadMatcher(path.string()); }); },
        py::arg("path"), kLoadDoc);
}

// The maps the last compute() left: the confidence (float32) and the right view's disparity
// (compute()'s dtype and convention, negated as OpenCV's right matchers give it).
void defLastFrameMaps(MatcherClass& cls)
{
    cls.def(
        "getConfidenceMap",
        [](Matcher& self) {
            const cv::Mat confidence = self.call([](StereoDTMatcher& m) {
                cv::Mat c;
                m.getConfidenceMap(c);
                return c;
            });
            return toArray(confidence);
        },
        headerDoc("getConfidenceMap"));
    cls.def(
        "getRightDisparity",
        [](Matcher& self, const py::object& dtype) {
            const int depth = outputDepth(dtype);
            const cv::Mat disparity = self.call([depth](StereoDTMatcher& m) {
                if (depth == CV_32F)
                {
                    cv::Mat_<float> d;
                    m.getRightDisparity(d);
                    return cv::Mat(d);
                }
                cv::Mat d;
                m.getRightDisparity(d);
                return d;
            });
            return toArray(disparity);
        },
        py::kw_only(), py::arg("dtype") = py::module_::import("numpy").attr("int16"),
        headerDoc("getRightDisparity"));
}

void defCompute(MatcherClass& cls)
{
    cls.def(
        "compute",
        [](Matcher& self, const py::object& left, const py::object& right,
           const py::object& dtype) {
            const int depth = outputDepth(dtype);
            // Checked and viewed with the GIL; the arrays stay alive (l, r) until the end.
            const InputImage l = toInputImage(left, "left"), r = toInputImage(right, "right");
            const cv::Mat disparity = self.call([&](StereoDTMatcher& m) {
                if (depth == CV_32F)
                {
                    cv::Mat_<float> d;  // a fixed CV_32F output: pixels
                    m.compute(l.mat, r.mat, d);
                    return cv::Mat(d);
                }
                cv::Mat d;  // the default CV_16S output: disparity * 16
                m.compute(l.mat, r.mat, d);
                return d;
            });
            return toArray(disparity);
        },
        py::arg("left"), py::arg("right"), py::kw_only(),
        py::arg("dtype") = py::module_::import("numpy").attr("int16"), kComputeDoc);
}

std::string classDoc()
{
    std::string doc = std::string(kPythonIntro) + headerDoc("StereoDTMatcher") +
                      "\n\nExecutionMode (" + headerDoc("ExecutionMode") + "):";
    for (const char* mode : { "EXEC_AUTO", "EXEC_REFERENCE", "EXEC_OPENCL" })
        doc += std::string("\n    ") + mode + ": " + headerDoc(mode);
    return doc;
}

void defExecutionModes(py::module_& m, MatcherClass& cls)
{
    const std::pair<const char*, int> modes[] = { { "EXEC_AUTO", StereoDTMatcher::EXEC_AUTO },
                                                  { "EXEC_REFERENCE",
                                                    StereoDTMatcher::EXEC_REFERENCE },
                                                  { "EXEC_OPENCL", StereoDTMatcher::EXEC_OPENCL } };
    for (const auto& mode : modes)
    {
        cls.attr(mode.first) = mode.second;
        m.attr(("StereoDTMatcher_" + std::string(mode.first)).c_str()) =
            mode.second;  // cv2's naming
    }
}

}  // namespace

void bindStereoDTMatcher(py::module_& m)
{
    static const std::string doc = classDoc();
    MatcherClass cls(m, "StereoDTMatcher", doc.c_str());
    defCreate(cls);
    defCompute(cls);
    defLastFrameMaps(cls);
    defParameters(cls);
    defReports(cls);
    defWeights(cls);
    defPersistence(cls);
    defExecutionModes(m, cls);
    cls.def("__repr__", [](Matcher& self) {
        return self.call([](StereoDTMatcher& s) {
            return cv::format("<opencv_dt.StereoDTMatcher numDisparities=%d minDisparity=%d "
                              "blockSize=%d weights=%s>",
                              s.getNumDisparities(), s.getMinDisparity(), s.getBlockSize(),
                              s.getWeightsInfo().c_str());
        });
    });
    // cv2's spelling of the factory: the same function object, both overloads.
    m.attr("StereoDTMatcher_create") = cls.attr("create");
}

}  // namespace opencv_dt_python
