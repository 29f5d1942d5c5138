// softgrasp.Surface: the object surfaces of host/softgrasp/geometry (superquadric, composite) and
// host/softgrasp/mesh (triangle meshes), built by the object schema's own reader
// (read_object_spec: the `object:` part of every document), with queries vectorised over
// (n, 3) arrays of points. The GIL is released during the loops.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "bindings.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/grasp/grasp_object.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/eval_input.hpp"

namespace py = pybind11;
using namespace softgrasp;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

struct PySurface {
  std::shared_ptr<const Surface> s;
  GraspObject object;
};

/// (n, 3) or (3,) -> rows; `single` when the input had no batch axis.
Array points_arg(py::handle obj, const char* name, bool& single) {
  Array a = Array::ensure(obj);
  if (!a || a.ndim() < 1 || a.ndim() > 2 || a.shape(a.ndim() - 1) != 3)
    throw InputError(name, "must have shape (3,) or (n, 3) [m]");
  for (py::ssize_t j = 0; j < a.size(); ++j)
    if (!std::isfinite(a.data()[j])) throw InputError(std::string(name) + "[flat " + std::to_string(j) + "]", "must be finite");
  single = a.ndim() == 1;
  return a;
}

py::object maybe_single(py::array a, bool single) { return single ? py::object(a[py::int_(0)]) : py::object(a); }

py::dict point_at(const PySurface& self, py::handle pts) {
  bool single = false;
  const Array a = points_arg(pts, "points_m", single);
  const py::ssize_t n = single ? 1 : a.shape(0);
  py::array_t<double> p({n, py::ssize_t(3)}), nrm({n, py::ssize_t(3)}), kap({n, py::ssize_t(2)}),
      dirs({n, py::ssize_t(2), py::ssize_t(3)});
  double *pp = p.mutable_data(), *np = nrm.mutable_data(), *kp = kap.mutable_data(), *dp = dirs.mutable_data();
  const double* in = a.data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t i = 0; i < n; ++i) {
      const SurfacePoint sp = self.s->point_at({in[3 * i], in[3 * i + 1], in[3 * i + 2]});
      for (int j = 0; j < 3; ++j) {
        pp[3 * i + j] = sp.p_B_m[j], np[3 * i + j] = sp.n_B[j];
        dp[6 * i + j] = sp.d1_B[j], dp[6 * i + 3 + j] = sp.d2_B[j];
      }
      kp[2 * i] = sp.kappa1_per_m, kp[2 * i + 1] = sp.kappa2_per_m;
    }
  }
  py::dict d;
  d["points_m"] = maybe_single(p, single), d["normals"] = maybe_single(nrm, single);
  d["curvatures_per_m"] = maybe_single(kap, single), d["directions"] = maybe_single(dirs, single);
  return d;
}

py::dict closest(const PySurface& self, py::handle pts) {
  bool single = false;
  const Array a = points_arg(pts, "points_m", single);
  const py::ssize_t n = single ? 1 : a.shape(0);
  py::array_t<double> p({n, py::ssize_t(3)}), nrm({n, py::ssize_t(3)}), dist(n);
  double *pp = p.mutable_data(), *np = nrm.mutable_data(), *dd = dist.mutable_data();
  const double* in = a.data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t i = 0; i < n; ++i) {
      const ClosestPoint c = self.s->closest({in[3 * i], in[3 * i + 1], in[3 * i + 2]});
      for (int j = 0; j < 3; ++j) pp[3 * i + j] = c.p_B_m[j], np[3 * i + j] = c.n_B[j];
      dd[i] = c.signed_distance_m;
    }
  }
  py::dict d;
  d["points_m"] = maybe_single(p, single), d["normals"] = maybe_single(nrm, single);
  d["signed_distance_m"] = single ? py::object(py::float_(dist.at(0))) : py::object(dist);
  return d;
}

py::array_t<double> rows(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int j = 0; j < 3; ++j) a.mutable_at(i, j) = v[i][j];
  return a;
}

}  // namespace

void bind_surface(py::module_& m) {
  py::class_<PySurface>(m, "Surface")
      .def_static(
          "_from_object_json",
          [](const std::string& text, const std::string& base_dir) {
            nlohmann::json doc = parse_document(text, "object.json");
            set_document_directory(base_dir);
            PySurface s;
            s.object = read_object_spec(doc, "object");
            s.s = object_surface(s.object);
            return s;
          },
          py::arg("text"), py::arg("base_dir"))
      .def_property_readonly("kind", [](const PySurface& s) { return std::string(s.s->kind()); })
      .def_property_readonly("volume_m3", [](const PySurface& s) { return s.s->volume_m3(); })
      .def_property_readonly("extent_m", [](const PySurface& s) { return s.s->extent_m(); })
      .def_property_readonly("mass_kg", [](const PySurface& s) -> py::object {
        return s.object.mass_kg ? py::object(py::float_(*s.object.mass_kg)) : py::none();
      })
      .def("inertia_kg_m2", [](const PySurface& s, double mass_kg) {
        if (!(mass_kg > 0) || !std::isfinite(mass_kg)) throw InputError("mass_kg", "must be > 0 kg");
        const Eigen::Matrix3d I = s.s->inertia_kg_m2(mass_kg);
        py::array_t<double> a({3, 3});
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) a.mutable_at(i, j) = I(i, j);
        return a;
      }, py::arg("mass_kg"))
      .def("point_at", &point_at, py::arg("points_m"))
      .def("closest", &closest, py::arg("points_m"))
      .def("candidates", [](const PySurface& s, int count) {
        if (count < 1 || count > 10000000) throw InputError("count", "must be in [1, 1e7]");
        std::vector<Eigen::Vector3d> v;
        {
          py::gil_scoped_release nogil;
          v = s.s->candidates(count);
        }
        return rows(v);
      }, py::arg("count"))
      .def("triangles", [](const PySurface& s) {
        const SurfaceTriangles t = s.s->triangles();
        py::array_t<int> f({static_cast<py::ssize_t>(t.triangles.size()), py::ssize_t(3)});
        for (std::size_t i = 0; i < t.triangles.size(); ++i)
          for (int j = 0; j < 3; ++j) f.mutable_at(i, j) = t.triangles[i][j];
        return py::make_tuple(rows(t.vertices_m), f);
      })
      .def("_schema_json", [](const PySurface& s) { return s.s->schema_json().dump(); });
}
