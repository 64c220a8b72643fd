#include "turbine_matching/cloud_layout.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace turbine_matching {
namespace {

const char* typeName(std::uint8_t t) {
  switch (t) {
    case kInt8:
      return "int8";
    case kUint8:
      return "uint8";
    case kInt16:
      return "int16";
    case kUint16:
      return "uint16";
    case kInt32:
      return "int32";
    case kUint32:
      return "uint32";
    case kFloat32:
      return "float32";
    case kFloat64:
      return "float64";
    default:
      return "unknown";
  }
}

/// Reads one scalar of `datatype` at `p` (little-endian host, checked by validateLayout).
double readScalar(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case kInt8:
      return double(*reinterpret_cast<const std::int8_t*>(p));
    case kUint8:
      return double(*p);
    case kInt16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case kUint16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case kInt32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case kUint32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case kFloat32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case kFloat64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

bool hostIsLittleEndian() {
  const std::uint16_t one = 1;
  std::uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

int findField(const CloudLayout& l, const std::string& name) {
  for (std::size_t i = 0; i < l.fields.size(); ++i)
    if (l.fields[i].name == name) return int(i);
  return -1;
}

std::string describeTimeFields(const CloudLayout& l) {
  std::ostringstream s;
  bool any = false;
  for (const auto& f : l.fields)
    if (f.name == "t" || f.name == "time" || f.name == "timestamp") {
      s << (any ? ", " : "") << typeName(f.datatype) << " `" << f.name << "`";
      any = true;
    }
  return any ? s.str() : "no t/time/timestamp field";
}

/// What a profile expects: field name and type.
struct Expectation {
  const char* field;
  std::uint8_t type;
};
bool expectationOf(LidarDriver d, Expectation* e) {
  switch (d) {
    case LidarDriver::kVelodyne:
      *e = {"time", kFloat32};
      return true;
    case LidarDriver::kOusterExample1:
      *e = {"t", kFloat32};
      return true;
    case LidarDriver::kOusterExample2:
    case LidarDriver::kOusterRos:
      *e = {"t", kUint32};
      return true;
    case LidarDriver::kLivox2:
      *e = {"timestamp", kFloat64};
      return true;
    default:
      return false;
  }
}

}  // namespace

std::size_t fieldTypeSize(std::uint8_t t) {
  switch (t) {
    case kInt8:
    case kUint8:
      return 1;
    case kInt16:
    case kUint16:
      return 2;
    case kInt32:
    case kUint32:
    case kFloat32:
      return 4;
    case kFloat64:
      return 8;
    default:
      return 0;
  }
}

std::string validateLayout(const CloudLayout& l, std::size_t data_size) {
  std::ostringstream e;
  if (l.is_bigendian && hostIsLittleEndian())
    return "big-endian data (is_bigendian true) is not supported";
  const std::uint64_t n = std::uint64_t(l.width) * l.height;
  if (n > 0 && l.point_step == 0) return "point_step is 0";
  for (const auto& f : l.fields) {
    const std::size_t sz = fieldTypeSize(f.datatype);
    if (sz == 0) {
      e << "field '" << f.name << "' has unknown datatype " << int(f.datatype);
      return e.str();
    }
    if (f.count == 0) {
      e << "field '" << f.name << "' has count 0";
      return e.str();
    }
    if (std::uint64_t(f.offset) + std::uint64_t(sz) * f.count > l.point_step) {
      e << "field '" << f.name << "' (offset " << f.offset << ", " << f.count << " x "
        << typeName(f.datatype) << ") does not fit in point_step " << l.point_step;
      return e.str();
    }
  }
  for (const char* axis : {"x", "y", "z"}) {
    int count = 0;
    for (const auto& f : l.fields)
      if (f.name == axis) {
        ++count;
        if (f.datatype != kFloat32 || f.count != 1) {
          e << "field '" << axis << "' is " << f.count << " x " << typeName(f.datatype)
            << ", expected 1 x float32";
          return e.str();
        }
      }
    if (count != 1) {
      e << (count == 0 ? "no field '" : "duplicated field '") << axis << "'";
      return e.str();
    }
  }
  // 64-bit arithmetic: width * point_step and row_step * height cannot overflow a uint64.
  const std::uint64_t row_bytes = std::uint64_t(l.width) * l.point_step;
  const std::uint64_t needed = l.height == 0 ? 0 : std::uint64_t(l.row_step) * l.height;
  if (row_bytes > std::numeric_limits<std::uint32_t>::max() ||
      row_bytes * l.height > std::uint64_t(std::numeric_limits<std::size_t>::max() / 2)) {
    e << "width x height x point_step overflows (" << l.width << " x " << l.height << " x "
      << l.point_step << ")";
    return e.str();
  }
  if (l.height > 0 && std::uint64_t(l.row_step) < row_bytes) {
    e << "row_step " << l.row_step << " < width " << l.width << " x point_step " << l.point_step;
    return e.str();
  }
  if (needed > data_size) {
    e << "data has " << data_size << " bytes, the layout needs row_step " << l.row_step
      << " x height " << l.height << " = " << needed;
    return e.str();
  }
  return "";
}

bool parseLidarDriver(const std::string& s, LidarDriver* out) {
  static const std::pair<const char*, LidarDriver> kNames[] = {
      {"auto", LidarDriver::kAuto},
      {"velodyne", LidarDriver::kVelodyne},
      {"ouster_example1", LidarDriver::kOusterExample1},
      {"ouster_example2", LidarDriver::kOusterExample2},
      {"ouster_ros", LidarDriver::kOusterRos},
      {"livox_ros_driver2", LidarDriver::kLivox2}};
  for (const auto& kv : kNames)
    if (s == kv.first) {
      *out = kv.second;
      return true;
    }
  return false;
}

std::string toString(LidarDriver d) {
  switch (d) {
    case LidarDriver::kAuto:
      return "auto";
    case LidarDriver::kVelodyne:
      return "velodyne";
    case LidarDriver::kOusterExample1:
      return "ouster_example1";
    case LidarDriver::kOusterExample2:
      return "ouster_example2";
    case LidarDriver::kOusterRos:
      return "ouster_ros";
    case LidarDriver::kLivox2:
      return "livox_ros_driver2";
  }
  return "?";
}

std::string toString(TimeUnit u) {
  switch (u) {
    case TimeUnit::kNone:
      return "none";
    case TimeUnit::kRelativeSeconds:
      return "s from the stamp";
    case TimeUnit::kRelativeNanoseconds:
      return "ns from the stamp";
    case TimeUnit::kScanFraction:
      return "fraction of the scan period from the stamp";
    case TimeUnit::kAbsoluteNanoseconds:
      return "absolute ns";
    case TimeUnit::kAbsoluteSeconds:
      return "absolute s";
  }
  return "?";
}

namespace {
/// Calls f(i, bytes of point i) row by row (no division per point: point i = row i / width,
/// column i % width).
template <typename F>
void forEachPoint(const CloudLayout& l, const std::uint8_t* data, F&& f) {
  std::size_t i = 0;
  for (std::uint32_t r = 0; r < l.height; ++r) {
    const std::uint8_t* p = data + std::size_t(r) * l.row_step;
    for (std::uint32_t c = 0; c < l.width; ++c, ++i, p += l.point_step) f(i, p);
  }
}

void copyXyz(const CloudLayout& l, const std::uint8_t* data,
             pcl::PointCloud<pcl::PointXYZ>* points) {
  points->resize(std::size_t(l.width) * l.height);
  points->width = l.width;
  points->height = l.height;
  points->is_dense = false;
  pcl::PointXYZ* const out = points->points.data();
  const std::size_t ox = l.fields[std::size_t(findField(l, "x"))].offset;
  const std::size_t oy = l.fields[std::size_t(findField(l, "y"))].offset;
  const std::size_t oz = l.fields[std::size_t(findField(l, "z"))].offset;
  forEachPoint(l, data, [&](std::size_t i, const std::uint8_t* p) {
    std::memcpy(&out[i].x, p + ox, 4);
    std::memcpy(&out[i].y, p + oy, 4);
    std::memcpy(&out[i].z, p + oz, 4);
  });
}

/// The field holding the point times: the driver's own when it is there with its type, else the
/// first scalar `t`, `time` or `timestamp`; -1 without one. A driver whose field is missing or of
/// another type is noted in r->profile_note.
int chooseTimeField(const CloudLayout& l, LidarDriver driver, ConvertResult* r) {
  Expectation ex{};
  if (expectationOf(driver, &ex)) {
    const int i = findField(l, ex.field);
    if (i >= 0 && l.fields[std::size_t(i)].datatype == ex.type &&
        l.fields[std::size_t(i)].count == 1)
      return i;
    r->profile_note = "lidar_driver " + toString(driver) + " expects " + typeName(ex.type) + " `" +
                      ex.field + "`, the cloud has " + describeTimeFields(l) +
                      ": the time is decided from the cloud instead (lidar_driver auto)";
  }
  for (const char* name : {"t", "time", "timestamp"}) {
    const int i = findField(l, name);
    if (i >= 0 && l.fields[std::size_t(i)].count == 1) return i;
  }
  return -1;
}

/// The raw time values of every point (one loop per type, not a switch per point).
void readRawTimes(const CloudLayout& l, const std::uint8_t* data, const CloudField& ft,
                  std::vector<double>* raw) {
  raw->resize(std::size_t(l.width) * l.height);
  double* const out = raw->data();
  const std::size_t ot = ft.offset;
  const auto readAll = [&](auto read) {
    forEachPoint(l, data, [&](std::size_t i, const std::uint8_t* p) { out[i] = read(p + ot); });
  };
  switch (ft.datatype) {
    case kUint32:
      readAll([](const std::uint8_t* p) {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return double(v);
      });
      break;
    case kFloat32:
      readAll([](const std::uint8_t* p) {
        float v;
        std::memcpy(&v, p, 4);
        return double(v);
      });
      break;
    case kFloat64:
      readAll([](const std::uint8_t* p) {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      });
      break;
    default: {
      const std::uint8_t type = ft.datatype;
      readAll([type](const std::uint8_t* p) { return readScalar(p, type); });
    }
  }
}

/// The finite raw values' range and the first of them.
struct RawTimeRange {
  double min = std::numeric_limits<double>::infinity(), max = -min, first = 0;
  bool have_first = false;
};
RawTimeRange rangeOf(const std::vector<double>& raw) {
  RawTimeRange t;
  for (const double v : raw)
    if (std::isfinite(v)) {
      t.min = std::min(t.min, v);
      t.max = std::max(t.max, v);
      if (!t.have_first) t.first = v, t.have_first = true;
    }
  return t;
}

/// The unit of the time field from its name, type and values; kNone when the field has no known
/// meaning.
TimeUnit unitOf(const CloudField& ft, const RawTimeRange& v, double stamp_s) {
  const bool is_float = ft.datatype == kFloat32 || ft.datatype == kFloat64;
  if (ft.name == "t" && ft.datatype == kUint32) return TimeUnit::kRelativeNanoseconds;
  // ouster_example 2018 stores the fraction of the scan, Jan 2019 the ns as a float.
  if (ft.name == "t" && ft.datatype == kFloat32)
    return v.max <= 1.0 + 1e-6 ? TimeUnit::kScanFraction : TimeUnit::kRelativeNanoseconds;
  if (ft.name == "time" && is_float) return TimeUnit::kRelativeSeconds;
  if (ft.name == "timestamp" && is_float && v.have_first) {
    // Absolute ns (livox_ros_driver2), absolute s (e.g. Hesai), or s from the stamp.
    if (std::abs(v.first * 1e-9 - stamp_s) < 10.0) return TimeUnit::kAbsoluteNanoseconds;
    if (std::abs(v.first - stamp_s) < 10.0) return TimeUnit::kAbsoluteSeconds;
    return TimeUnit::kRelativeSeconds;
  }
  return TimeUnit::kNone;
}

/// A raw value in `unit` as seconds from the stamp.
double secondsFromStamp(double raw, TimeUnit unit, double stamp_s, double scan_period_s) {
  switch (unit) {
    case TimeUnit::kRelativeSeconds:
      return raw;
    case TimeUnit::kRelativeNanoseconds:
      return raw * 1e-9;
    case TimeUnit::kScanFraction:
      return raw * scan_period_s;
    case TimeUnit::kAbsoluteNanoseconds:
      return (raw - stamp_s * 1e9) * 1e-9;
    case TimeUnit::kAbsoluteSeconds:
      return raw - stamp_s;
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

/// Every point's time in seconds from the stamp into *times_s; outside the scan window [lo, hi]:
/// NaN, counted in r->time_out_of_scan; the in-window range into r->time_min_s / time_max_s.
void writeTimes(const std::vector<double>& raw, double stamp_s, double scan_period_s, double lo,
                double hi, std::vector<float>* times_s, ConvertResult* r) {
  times_s->resize(raw.size());
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const double t = secondsFromStamp(raw[i], r->unit, stamp_s, scan_period_s);
    if (!(t >= lo && t <= hi)) {
      ++r->time_out_of_scan;
      (*times_s)[i] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    (*times_s)[i] = float(t);
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  if (tmin <= tmax) {
    r->time_min_s = tmin;
    r->time_max_s = tmax;
  }
}
}  // namespace

ConvertResult convertCloud(const CloudLayout& l, const std::uint8_t* data, std::size_t data_size,
                           double stamp_s, const ConvertOptions& opt,
                           pcl::PointCloud<pcl::PointXYZ>* points, std::vector<float>* times_s) {
  ConvertResult r;
  times_s->clear();
  r.error = validateLayout(l, data_size);
  if (l.width > 0 && l.height > 0 && data == nullptr && r.error.empty()) r.error = "no data";
  if (!r.error.empty()) {
    points->clear();
    return r;
  }
  // not cleared first: a caller's reused cloud (ScanRegistrar's) keeps its constructed points and
  // copyXyz overwrites x, y, z of every one (no value-initialization of 65k points per scan)
  const std::size_t n = std::size_t(l.width) * l.height;
  r.points = n;
  copyXyz(l, data, points);

  // ---- which field holds the time, and in which unit
  Expectation ex{};
  const bool explicit_profile = expectationOf(opt.driver, &ex);
  const int tf = chooseTimeField(l, opt.driver, &r);
  if (tf < 0 || n == 0) {
    if (explicit_profile && r.profile_note.empty() && n > 0)
      r.profile_note = "no usable time field: scans are not de-skewed";
    return r;
  }
  const CloudField& ft = l.fields[std::size_t(tf)];
  r.time_field = ft.name;
  static thread_local std::vector<double> raw;  // reused by the calling thread: no allocation
  readRawTimes(l, data, ft, &raw);
  const RawTimeRange v = rangeOf(raw);
  r.unit = unitOf(ft, v, stamp_s);
  if (r.unit == TimeUnit::kNone) {
    if (r.profile_note.empty())
      r.profile_note = std::string("time field ") + typeName(ft.datatype) + " `" + ft.name +
                       "` has no known meaning: scans are not de-skewed";
    r.time_field.clear();
    return r;
  }
  if (explicit_profile && r.profile_note.empty() && opt.driver == LidarDriver::kLivox2 &&
      r.unit != TimeUnit::kAbsoluteNanoseconds)
    r.profile_note =
        "lidar_driver livox_ros_driver2: `timestamp` values are not absolute ns near the "
        "stamp; read as " +
        toString(r.unit);

  // ---- to seconds from the stamp; outside the scan window: NaN and counted
  const double lo = -opt.scan_period_s - opt.time_margin_s,
               hi = opt.scan_period_s + opt.time_margin_s;
  writeTimes(raw, stamp_s, opt.scan_period_s, lo, hi, times_s, &r);
  if (r.time_out_of_scan * 2 > n && r.profile_note.empty()) {
    std::ostringstream s;
    s << r.time_out_of_scan << " of " << n << " point times (" << typeName(ft.datatype) << " `"
      << ft.name << "` read as " << toString(r.unit) << ", values " << v.min << " .. " << v.max
      << ") are outside the scan window [" << lo << ", " << hi << "] s: wrong lidar_driver or "
      << "scan_duration_s?";
    r.profile_note = s.str();
  }
  return r;
}

}  // namespace turbine_matching
