// normpack._normpack's vector codec: (N, 3) float arrays to uint64 codes and
// back through VectorCodec, the GIL released around each batch; and version-3
// .npk bytes. Names and docstrings are normpack/vectors.py's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "normpack/container.hpp"
#include "normpack/vector_codec.hpp"

namespace py = pybind11;
using namespace normpack;

namespace {

MagnitudeScale parse_scale(const std::string& s) {
  if (s == "log" || s == "logarithmic") return MagnitudeScale::logarithmic;
  if (s == "linear") return MagnitudeScale::linear;
  throw py::value_error("magnitude scale must be 'log' or 'linear', got '" + s + "'");
}

py::dict bounds_dict(const VectorBounds& b) {
  py::dict d;
  d["max_angle"] = b.max_angle;
  d["max_abs_error"] = b.max_abs_error;
  if (b.max_rel_magnitude) d["max_rel_magnitude"] = *b.max_rel_magnitude;
  if (b.max_rel_error) d["max_rel_error"] = *b.max_rel_error;
  if (b.max_abs_magnitude) d["max_abs_magnitude"] = *b.max_abs_magnitude;
  return d;
}

py::dict spec_dict(const VectorCodecSpec& s) {
  py::dict d;
  d["method"] = s.direction.method;
  d["base"] = s.direction.base;
  d["bits"] = s.direction.bits;
  d["scale"] = s.scale == MagnitudeScale::logarithmic ? "log" : "linear";
  d["magnitude_bits"] = s.magnitude_bits;
  d["min_magnitude"] = s.min_magnitude;
  d["max_magnitude"] = s.max_magnitude;
  d["magnitude_step"] = s.magnitude_step;
  d["name"] = s.name();
  return d;
}

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using CodeArray = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>;

std::span<const Float3> float3s(const FloatArray& a, const char* what) {
  if (a.ndim() < 1 || a.shape(a.ndim() - 1) != 3)
    throw py::value_error(std::string(what) + ": expected an array whose last axis is 3 (x y z)");
  return {reinterpret_cast<const Float3*>(a.data()), static_cast<std::size_t>(a.size() / 3)};
}

}  // namespace

void bind_vectors(py::module_& m) {
  py::class_<VectorCodec>(m, "_VectorCodec")
      .def(py::init([](std::string method, std::string base, unsigned bits, const std::string& scale,
                       unsigned magnitude_bits, double lo, double hi, double step) {
             VectorCodecSpec s;
             s.direction = {std::move(method), std::move(base), bits};
             s.scale = parse_scale(scale);
             s.magnitude_bits = magnitude_bits;
             s.min_magnitude = lo;
             s.max_magnitude = hi;
             s.magnitude_step = step;
             return std::make_unique<VectorCodec>(s);
           }),
           py::arg("method"), py::arg("base"), py::arg("bits"), py::arg("scale"), py::arg("magnitude_bits"),
           py::arg("min_magnitude"), py::arg("max_magnitude"), py::arg("magnitude_step") = 0.0,
           py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("spec", [](const VectorCodec& c) { return spec_dict(c.spec()); })
      .def_property_readonly("bounds", [](const VectorCodec& c) { return bounds_dict(c.bounds()); })
      .def_property_readonly("bits", &VectorCodec::bits)
      .def_property_readonly("direction_bits", &VectorCodec::direction_bits)
      .def_property_readonly("magnitude_bits", &VectorCodec::magnitude_bits)
      .def_property_readonly("name", &VectorCodec::name)
      .def("is_valid", &VectorCodec::is_valid)
      // -> (codes, invalid count, first invalid, out-of-range count, first out of range)
      .def("encode", [](const VectorCodec& c, const FloatArray& a) {
        const std::span<const Float3> in = float3s(a, "encode");
        std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim() - 1);
        py::array_t<std::uint64_t> out(shape);
        VectorEncodeReport r;
        {
          py::gil_scoped_release release;
          r = c.encode(in, std::span<std::uint64_t>(out.mutable_data(), in.size()));
        }
        const auto idx = [](std::size_t i) { return i == kNoIndex ? py::object(py::none()) : py::object(py::int_(i)); };
        return py::make_tuple(out, r.invalid_count, idx(r.first_invalid), r.out_of_range_count,
                              idx(r.first_out_of_range));
      })
      // -> (vectors, invalid count, first invalid)
      .def("decode", [](const VectorCodec& c, const CodeArray& codes) {
        std::vector<py::ssize_t> shape(codes.shape(), codes.shape() + codes.ndim());
        shape.push_back(3);
        py::array_t<float> out(shape);
        DecodeReport r;
        {
          py::gil_scoped_release release;
          r = c.decode(std::span<const std::uint64_t>(codes.data(), static_cast<std::size_t>(codes.size())),
                       std::span<Float3>(reinterpret_cast<Float3*>(out.mutable_data()), static_cast<std::size_t>(codes.size())));
        }
        return py::make_tuple(out, r.invalid_count, r.first_invalid == kNoIndex ? py::object(py::none())
                                                                                 : py::object(py::int_(r.first_invalid)));
      });

  m.def(
      "fewest_bits_for_vectors",
      [](py::object max_angle_deg, py::object max_rel_magnitude, py::object max_abs_error, py::object max_rel_error,
         double lo, double hi, bool table_free) -> py::object {
        VectorTargets t;
        const auto opt = [](const py::object& o) -> std::optional<double> {
          if (o.is_none()) return std::nullopt;
          return o.cast<double>();
        };
        t.max_angle_deg = opt(max_angle_deg);
        t.max_rel_magnitude = opt(max_rel_magnitude);
        t.max_abs_error = opt(max_abs_error);
        t.max_rel_error = opt(max_rel_error);
        t.min_magnitude = lo;
        t.max_magnitude = hi;
        t.table_free_only = table_free;
        std::optional<VectorCodecSpec> s;
        {
          py::gil_scoped_release release;
          s = fewest_bits_for_vectors(t);
        }
        if (!s) return py::none();
        return spec_dict(*s);
      },
      py::arg("max_angle_deg"), py::arg("max_rel_magnitude"), py::arg("max_abs_error"), py::arg("max_rel_error"),
      py::arg("min_magnitude"), py::arg("max_magnitude"), py::arg("table_free"));

  m.def("magnitude_range", [](const FloatArray& a) -> py::object {
    const auto r = magnitude_range(float3s(a, "magnitude_range"));
    if (!r) return py::none();
    return py::make_tuple(r->first, r->second);
  });

  m.def("npk_bytes_from_vectors", [](const VectorCodec& c, const FloatArray& a, bool zstd, int level) {
    const std::span<const Float3> in = float3s(a, "save_npk");
    NpkWriteOptions o;
    o.zstd = zstd;
    o.zstd_level = level;
    std::vector<std::byte> bytes;
    {
      py::gil_scoped_release release;
      bytes = write_npk(c, in, o);
    }
    return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  });
}
