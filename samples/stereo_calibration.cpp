// SPDX-License-Identifier: Apache-2.0
#include "stereo_calibration.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace cv { namespace dt { namespace sample {

namespace {

/** One "key: value" (KITTI) or "key=value" (Middlebury) line of a text calibration file. */
struct Entry
{
    int line = 0;
    std::string value;
};

struct TextFile
{
    std::string path;
    std::map<std::string, Entry> entries;
};

[[noreturn]] void fail(const std::string& path, const std::string& where, const std::string& what)
{
    CV_Error(Error::StsParseError, path + (where.empty() ? "" : ", " + where) + ": " + what);
}

std::string trim(const std::string& s)
{
    const size_t b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

/** Splits each line at its first ':' or '=' (whichever comes first); other lines are ignored. */
TextFile readTextFile(const std::string& path)
{
    std::ifstream in(path);
    if (!in) fail(path, "", "cannot open the calibration file");
    TextFile file{ path, {} };
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
    {
        const size_t sep = line.find_first_of(":=");
        if (sep == std::string::npos) continue;
        const std::string key = trim(line.substr(0, sep));
        const auto done = file.entries.emplace(key, Entry{ n, trim(line.substr(sep + 1)) });
        if (!done.second)
            fail(path, "line " + std::to_string(n),
                 "the key " + key + " is given again (first on line " +
                     std::to_string(done.first->second.line) + "): expected once");
    }
    return file;
}

/** Exactly `count` finite numbers from an entry; brackets and ';' (Middlebury's matrices) count
as spaces. */
std::vector<double> numbers(const TextFile& file, const std::string& key, size_t count,
                            const char* meaning)
{
    const auto it = file.entries.find(key);
    if (it == file.entries.end())
        fail(file.path, "key " + key, std::string("missing; expected ") + meaning);
    std::string text = it->second.value;
    for (char& c : text)
        if (c == '[' || c == ']' || c == ';') c = ' ';
    std::istringstream in(text);
    std::vector<double> out;
    std::string token;
    while (in >> token)
    {
        size_t used = 0;
        double v = 0;
        try
        {
            v = std::stod(token, &used);
        }
        catch (const std::exception&)
        {
            used = 0;
        }
        if (used != token.size() || !std::isfinite(v))
            fail(file.path, "line " + std::to_string(it->second.line) + " (" + key + ")",
                 "'" + token + "' is not a finite number; expected " + meaning);
        out.push_back(v);
    }
    if (out.size() != count)
        fail(file.path, "line " + std::to_string(it->second.line) + " (" + key + ")",
             "has " + std::to_string(out.size()) + " numbers; expected " + meaning);
    return out;
}

Matx34d projection(const TextFile& file, const std::string& key)
{
    const std::vector<double> v =
        numbers(file, key, 12, "12 numbers (a 3x4 projection matrix, row by row)");
    Matx34d p;
    for (int i = 0; i < 12; ++i) p.val[i] = v[i];
    return p;
}

bool near(double a, double b)
{
    return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(a));
}

/** Rectified horizontal pair from the two 3x4 projections P = K [I | t] (P(0,3) = f * tx):
same focal length and rows, the right camera on the right (its tx smaller). */
StereoCalibration fromProjections(const Matx34d& l, const Matx34d& r, const std::string& path,
                                  const std::string& keys)
{
    const std::string where = "keys " + keys;
    if (!(l(0, 0) > 0) || !near(l(0, 0), l(1, 1)))
        fail(path, where,
             "the left projection's focal lengths must be equal and positive (a rectified pair)");
    if (!near(l(0, 0), r(0, 0)) || !near(l(1, 1), r(1, 1)) || !near(l(1, 2), r(1, 2)))
        fail(path, where,
             "the two projections differ in focal length or cy: expected a rectified pair");
    // Not exact: KITTI's P_rect_03 is offset from camera 0 by 2 px vertically (0.5 % of the
    // horizontal offset), from the small residual of its rectification.
    if (!near(l(1, 3), r(1, 3)) && std::abs(l(1, 3) - r(1, 3)) > 1e-2 * std::abs(l(0, 3) - r(0, 3)))
        fail(path, where,
             "the cameras are displaced vertically: expected a horizontal (left-right) pair");
    StereoCalibration c;
    c.focal = l(0, 0);
    c.cx = l(0, 2);
    c.cy = l(1, 2);
    c.doffs = r(0, 2) - l(0, 2);
    c.baseline = (l(0, 3) - r(0, 3)) / c.focal;
    if (!(c.baseline > 0))
        fail(path, where,
             "the right camera is not to the right of the left one (P(0,3) of the right must be "
             "smaller): expected the left view first");
    return c;
}

StereoCalibration readKitti(const TextFile& file, const std::string& left, const std::string& right,
                            const char* format)
{
    StereoCalibration c = fromProjections(projection(file, left), projection(file, right),
                                          file.path, left + "/" + right);
    c.metresPerUnit = 1.0;
    c.format = format;
    return c;
}

StereoCalibration readMiddlebury(const TextFile& file)
{
    const char* camera = "a 3x3 camera matrix [f 0 cx; 0 f cy; 0 0 1]";
    const std::vector<double> k0 = numbers(file, "cam0", 9, camera),
                              k1 = numbers(file, "cam1", 9, camera);
    StereoCalibration c;
    c.focal = k0[0];
    c.cx = k0[2];
    c.cy = k0[5];
    c.doffs = numbers(file, "doffs", 1, "one number (cx of cam1 minus cx of cam0, pixels)")[0];
    c.baseline = numbers(file, "baseline", 1, "one number (the baseline in millimetres)")[0];
    if (!(c.focal > 0) || !near(k0[0], k1[0]) || !near(k0[5], k1[5]))
        fail(file.path, "keys cam0/cam1",
             "expected a rectified pair: equal positive focal lengths and equal cy");
    if (!(c.baseline > 0))
        fail(file.path, "key baseline", "expected a positive number of millimetres");
    c.metresPerUnit = 1e-3;
    c.format = "middlebury2014";
    return c;
}

bool isFileStorage(const std::string& path)
{
    for (const char* ext : { ".yml", ".yaml", ".xml", ".json", ".yml.gz", ".yaml.gz", ".xml.gz" })
    {
        const std::string e(ext);
        if (path.size() > e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0)
            return true;
    }
    return false;
}

/** The matrix under key as CV_64F, empty if there is none; rows < 0: any size. */
Mat readMatrix(const FileStorage& fs, const std::string& path, const std::string& key, int rows,
               int cols)
{
    Mat m;
    try
    {
        fs[key] >> m;
    }
    catch (const cv::Exception&)
    {
        m.release();
    }
    if (m.empty()) return m;
    if ((rows >= 0 && (m.rows != rows || m.cols != cols)) || m.channels() != 1)
        fail(path, "key " + key,
             "is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + "x" +
                 std::to_string(m.channels()) + "; expected a single-channel " +
                 (rows >= 0 ? std::to_string(rows) + "x" + std::to_string(cols) + " " : "") +
                 "matrix");
    m.convertTo(m, CV_64F);
    if (!checkRange(m)) fail(path, "key " + key, "holds a non-finite value");
    return m;
}

FileStorage openFileStorage(const std::string& path)
{
    FileStorage fs;
    try
    {
        fs.open(path, FileStorage::READ);
    }
    catch (const cv::Exception& e)
    {
        fail(path, "", "not a valid OpenCV file: " + e.msg);
    }
    if (!fs.isOpened()) fail(path, "", "cannot open the OpenCV calibration file");
    return fs;
}

/** Q of cv::stereoRectify: [1 0 0 -cx; 0 1 0 -cy; 0 0 0 f; 0 0 -1/Tx (cx - cx')/Tx], Tx = -B. */
StereoCalibration fromQ(const Mat& q, const std::string& path)
{
    if (!(q.at<double>(2, 3) > 0) || !(q.at<double>(3, 2) > 0))
        fail(path, "key Q",
             "expected Q of cv::stereoRectify for a left-right pair (Q(2,3) = f > 0, Q(3,2) = 1/B "
             "> 0)");
    StereoCalibration c;
    c.focal = q.at<double>(2, 3);
    c.cx = -q.at<double>(0, 3);
    c.cy = -q.at<double>(1, 3);
    c.baseline = 1.0 / q.at<double>(3, 2);
    c.doffs = q.at<double>(3, 3) * c.baseline;
    return c;
}

StereoCalibration readFileStorage(const std::string& path)
{
    const FileStorage fs = openFileStorage(path);
    const Mat p1 = readMatrix(fs, path, "P1", 3, 4), p2 = readMatrix(fs, path, "P2", 3, 4);
    StereoCalibration c;
    if (!p1.empty() && !p2.empty())
        c = fromProjections(Matx34d(p1), Matx34d(p2), path, "P1/P2");
    else
    {
        const Mat q = readMatrix(fs, path, "Q", 4, 4);
        if (q.empty())
            fail(
                path, "",
                "has neither P1 and P2 nor Q: expected the extrinsics written by cv::stereoRectify "
                "(OpenCV's stereo_calib sample)");
        c = fromQ(q, path);
    }
    c.format = "opencv";
    return c;
}

}  // namespace

StereoCalibration readCalibration(const std::string& path)
{
    if (isFileStorage(path)) return readFileStorage(path);
    const TextFile file = readTextFile(path);
    if (file.entries.count("P_rect_02"))
        return readKitti(file, "P_rect_02", "P_rect_03", "kitti-raw");
    if (file.entries.count("P2")) return readKitti(file, "P2", "P3", "kitti");
    if (file.entries.count("cam0")) return readMiddlebury(file);
    fail(path, "",
         "unknown calibration format: expected KITTI (P_rect_02:/P_rect_03: or P2:/P3: lines), "
         "Middlebury 2014 (cam0=, cam1=, doffs=, baseline=) or an OpenCV .yml/.xml with P1, P2 or "
         "Q");
}

OpenCVRectification readOpenCVRectification(const std::string& intrinsicsPath,
                                            const std::string& extrinsicsPath)
{
    OpenCVRectification r;
    const FileStorage in = openFileStorage(intrinsicsPath), ex = openFileStorage(extrinsicsPath);
    const auto need = [](const FileStorage& fs, const std::string& path, const char* key, int rows,
                         int cols, const char* file) {
        Mat m = readMatrix(fs, path, key, rows, cols);
        if (m.empty())
            fail(path, std::string("key ") + key,
                 std::string("missing; expected OpenCV's ") + file);
        return m;
    };
    const char* intrinsics = "intrinsics file (M1, D1, M2, D2)";
    const char* extrinsics = "extrinsics file (R, T, R1, R2, P1, P2, Q)";
    r.m1 = need(in, intrinsicsPath, "M1", 3, 3, intrinsics);
    r.d1 = need(in, intrinsicsPath, "D1", -1, -1, intrinsics);
    r.m2 = need(in, intrinsicsPath, "M2", 3, 3, intrinsics);
    r.d2 = need(in, intrinsicsPath, "D2", -1, -1, intrinsics);
    r.r1 = need(ex, extrinsicsPath, "R1", 3, 3, extrinsics);
    r.r2 = need(ex, extrinsicsPath, "R2", 3, 3, extrinsics);
    r.p1 = need(ex, extrinsicsPath, "P1", 3, 4, extrinsics);
    r.p2 = need(ex, extrinsicsPath, "P2", 3, 4, extrinsics);
    for (const auto& d : { std::make_pair("D1", r.d1), std::make_pair("D2", r.d2) })
    {
        const int n = int(d.second.total());
        if (std::min(d.second.rows, d.second.cols) != 1 ||
            (n != 4 && n != 5 && n != 8 && n != 12 && n != 14))
            fail(intrinsicsPath, std::string("key ") + d.first,
                 "expected a row or column of 4, 5, 8, 12 or 14 distortion coefficients");
    }
    return r;
}

StereoCalibration loadCalibration(const std::string& calibPath, const std::string& intrinsicsPath,
                                  const std::string& extrinsicsPath, const std::string& unit)
{
    if (!calibPath.empty() && (!intrinsicsPath.empty() || !extrinsicsPath.empty()))
        CV_Error(Error::StsBadArg, "give the calibration either as --calib=FILE or as "
                                   "-i=intrinsics.yml -e=extrinsics.yml, not both");
    if (!intrinsicsPath.empty() && extrinsicsPath.empty())
        CV_Error(Error::StsBadArg, "-i=intrinsics.yml needs -e=extrinsics.yml (its P1, P2 or Q "
                                   "give the rectified geometry)");
    if (!extrinsicsPath.empty() && !isFileStorage(extrinsicsPath))
        fail(extrinsicsPath, "", "expected an OpenCV extrinsics file (.yml, .yaml, .xml or .json)");
    StereoCalibration c = readCalibration(calibPath.empty() ? extrinsicsPath : calibPath);
    if (!unit.empty()) c.metresPerUnit = parseLengthUnit(unit);
    return c;
}

double parseLengthUnit(const std::string& unit)
{
    if (unit == "m") return 1.0;
    if (unit == "cm") return 1e-2;
    if (unit == "mm") return 1e-3;
    CV_Error(Error::StsBadArg, "unknown length unit '" + unit + "': expected m, cm or mm");
}

Matx44d reprojectionMatrix(const StereoCalibration& c)
{
    return Matx44d(1, 0, 0, -c.cx, 0, 1, 0, -c.cy, 0, 0, 0, c.focal, 0, 0, 1.0 / c.baseline,
                   c.doffs / c.baseline);
}

}}}  // namespace cv::dt::sample
