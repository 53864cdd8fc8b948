// Tiling specifications and the runtime tile coder. A feature vector φ is a 1-D uint32 array of its
// active indices; a batch is a 2-D array, one row per observation (every φ of a coder has the same count).
#include <sstream>

#include "features.hpp"

namespace nexting::python {

namespace {


std::vector<input_range> to_ranges(const py::handle& obj) {
  auto a = as_array<double>(obj, "ranges", {-1, 2});
  std::vector<input_range> ranges(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < ranges.size(); ++i) ranges[i] = {a.at(i, 0), a.at(i, 1)};
  return ranges;
}

std::string describe(const tiling_spec& s) {
  std::ostringstream out;
  out << (s.type == tiling_spec::kind::strip ? "strip" : "joint") << "(resolution=" << s.resolution
      << ", tilings=" << s.tilings << ", " << (s.type == tiling_spec::kind::strip ? "inputs" : "pairs") << "=[";
  for (std::size_t k = 0; k < s.inputs.size(); k += s.dimensions()) {
    if (k) out << ", ";
    if (s.type == tiling_spec::kind::strip)
      out << s.inputs[k];
    else
      out << "(" << s.inputs[k] << ", " << s.inputs[k + 1] << ")";
  }
  out << "])";
  return out.str();
}

}  // namespace

void bind_features(py::module_& m) {
  py::class_<tiling_spec>(m, "TilingSpec",
                          "One tiling specification: R intervals per dimension and T tilings for each listed "
                          "input (strip) or pair of inputs (joint). Make one with nexting.strip or nexting.joint.")
      .def_property_readonly("kind", [](const tiling_spec& s) { return s.type == tiling_spec::kind::strip ? "strip" : "joint"; },
                             "'strip' or 'joint'.")
      .def_readonly("resolution", &tiling_spec::resolution, "R, intervals per dimension.")
      .def_readonly("tilings", &tiling_spec::tilings, "T, tilings per input or pair.")
      .def_property_readonly(
          "inputs",
          [](const tiling_spec& s) {
            py::list out;
            for (std::size_t k = 0; k < s.inputs.size(); k += s.dimensions())
              if (s.type == tiling_spec::kind::strip)
                out.append(s.inputs[k]);
              else
                out.append(py::make_tuple(s.inputs[k], s.inputs[k + 1]));
            return out;
          },
          "The tiled inputs (strip) or pairs of inputs (joint).")
      .def_property_readonly("active_count", &tiling_spec::active_count, "Active features this spec adds to every phi.")
      .def_property_readonly("tile_count", &tiling_spec::tile_count, "Features this spec owns in the exact layout.")
      .def("__eq__", [](const tiling_spec& a, const tiling_spec& b) { return a == b; }, py::is_operator())
      .def("__repr__", &describe);

  m.def(
      "strip",
      [](count resolution, count tilings, const std::vector<count>& inputs) {
        return tiling_spec::strip(resolution, tilings, std::vector<std::size_t>(inputs.begin(), inputs.end()));
      },
      py::arg("resolution"), py::arg("tilings"), py::arg("inputs"),
      "Strip tilings: each listed input gets `tilings` tilings of `resolution` intervals over its range.");
  m.def(
      "joint",
      [](count resolution, count tilings, const std::vector<std::array<count, 2>>& pairs) {
        std::vector<std::array<std::size_t, 2>> indices;
        for (const auto& pair : pairs) indices.push_back({pair[0], pair[1]});
        return tiling_spec::joint(resolution, tilings, indices);
      },
      py::arg("resolution"), py::arg("tilings"), py::arg("pairs"),
      "Joint tilings: each listed pair of inputs gets `tilings` tilings of a resolution x resolution grid.");

  py::class_<py_tile_coder>(m, "TileCoder",
                            "A tile coder built from a runtime layout (a list of TilingSpec). Maps an observation "
                            "x (d values, each linearly mapped from its range to [0, 1] and clamped there) to the "
                            "active indices of a binary feature vector phi of dimension n.")
      .def(py::init([](const py::handle& ranges, std::vector<tiling_spec> layout, count seed, bool bias,
                       count hash_memory) {
             tile_coder_options options;
             options.seed = seed;
             options.bias = bias;
             options.hash_memory = hash_memory;
             return std::make_unique<py_tile_coder>(to_ranges(ranges), std::move(layout), options);
           }),
           py::arg("ranges"), py::arg("layout"), py::kw_only(), py::arg("seed") = 0, py::arg("bias") = true,
           py::arg("hash_memory") = 0,
           "ranges: d (lo, hi) pairs, one per input. layout: TilingSpec list. seed: the random tiling offsets "
           "(the same seed gives the same features). bias: add one always-active feature, the last index. "
           "hash_memory: 0 for the exact layout, else hash the tiles into this many features.")
      .def_property_readonly("dimension", [](const py_tile_coder& c) { return c.coder.dimension(); },
                             "n, the dimension of phi.")
      .def_property_readonly("active_count", [](const py_tile_coder& c) { return c.coder.active_count(); },
                             "The number of active features in every phi (one per tiling, plus the bias).")
      .def_property_readonly("input_count", [](const py_tile_coder& c) { return c.coder.input_count(); },
                             "d, the number of inputs of an observation.")
      .def_property_readonly("layout", [](const py_tile_coder& c) { return c.coder.layout(); }, "The TilingSpec list.")
      .def_property_readonly(
          "ranges",
          [](const py_tile_coder& c) {
            py::array_t<double> out({static_cast<py::ssize_t>(c.coder.input_count()), py::ssize_t{2}});
            for (std::size_t i = 0; i < c.coder.input_count(); ++i) {
              out.mutable_at(i, 0) = c.coder.ranges()[i].lo;
              out.mutable_at(i, 1) = c.coder.ranges()[i].hi;
            }
            return out;
          },
          "The declared (lo, hi) range of each input, as a d x 2 array (a copy).")
      .def_property_readonly("seed", [](const py_tile_coder& c) { return c.coder.options().seed; },
                             "The seed of the random tiling offsets.")
      .def_property_readonly("bias", [](const py_tile_coder& c) { return c.coder.options().bias; },
                             "Whether the last feature, n - 1, is an always-active bias.")
      .def_property_readonly("hash_memory", [](const py_tile_coder& c) { return c.coder.options().hash_memory; },
                             "0 for the exact layout, else the number of hashed features.")
      .def_property_readonly(
          "clamp_counts",
          [](py_tile_coder& c) { return array_of(without_gil(c.busy, [&] { return c.coder.clamp_counts(); })); },
          "How often each input was outside its range and clamped, since construction or reset_clamp_counts() "
          "(a copy).")
      .def("reset_clamp_counts", [](py_tile_coder& c) { without_gil(c.busy, [&] { c.coder.reset_clamp_counts(); }); },
           "Sets every clamp count to 0.")
      .def(
          "scale",
          [](const py_tile_coder& c, const py::handle& xs) {
            auto a = as_array<double>(xs, "x");
            const std::size_t d = c.coder.input_count();
            detail::require((a.ndim() == 1 || a.ndim() == 2) && a.shape(a.ndim() - 1) == static_cast<py::ssize_t>(d),
                            "x must have ", d, " values, or be a T x ", d, " array");
            const std::size_t rows = a.ndim() == 1 ? 1 : static_cast<std::size_t>(a.shape(0));
            require_finite(a.data(), rows, d, "x");
            py::array_t<double> out(a.request().shape);
            std::uint64_t uncounted = 0;  // a view: the coder's counts are not touched
            for (std::size_t k = 0; k < rows * d; ++k)
              out.mutable_data()[k] = to_unit_interval(a.data()[k], c.coder.ranges()[k % d], uncounted);
            return out;
          },
          py::arg("x"),
          "x (d values, or T x d) scaled to [0, 1] from the input ranges and clamped, as encode scales it: a view "
          "of the coder's mapping (for plots, or the rows of questions), which counts no clamps. A new array.")
      .def(
          "encode",
          [](py_tile_coder& c, const py::handle& x) {
            auto a = as_private_array<double>(x, "x", {static_cast<long>(c.coder.input_count())});
            Eigen::Map<const Eigen::VectorXd> values(a.data(), a.shape(0));
            const auto active = without_gil(c.busy, [&] {
              c.coder.encode(values, c.phi);
              return c.phi.active();
            });
            return array_of(active);
          },
          py::arg("x"),
          "phi(x): the active feature indices (uint32, active_count of them). Raises ValueError, changing "
          "nothing, if x has the wrong size or a non-finite value.")
      .def(
          "encode_batch",
          [](py_tile_coder& c, const py::handle& xs) {
            // A private copy: checked whole, then read again without the GIL.
            auto a = as_private_array<double>(xs, "observations", {-1, static_cast<long>(c.coder.input_count())});
            const std::size_t rows = static_cast<std::size_t>(a.shape(0)), d = c.coder.input_count(),
                              k = c.coder.active_count();
            require_finite(a.data(), rows, d, "observations");  // checked first: on error nothing is counted
            py::array_t<std::uint32_t> out({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(k)});
            std::uint32_t* dst = out.mutable_data();
            const double* src = a.data();
            without_gil(c.busy, [&] {
              for (std::size_t r = 0; r < rows; ++r) {
                c.coder.encode(Eigen::Map<const Eigen::VectorXd>(src + r * d, static_cast<Eigen::Index>(d)), c.phi);
                std::copy(c.phi.begin(), c.phi.end(), dst + r * k);
              }
            });
            return out;
          },
          py::arg("observations"),
          "phi of every row of a T x d array, as a T x active_count uint32 array. Runs in C++ without the GIL.")
      .def("__repr__", [](const py_tile_coder& c) {
        std::ostringstream out;
        out << "TileCoder(inputs=" << c.coder.input_count() << ", specs=" << c.coder.layout().size()
            << ", dimension=" << c.coder.dimension() << ", active_count=" << c.coder.active_count()
            << ", seed=" << c.coder.options().seed << (c.coder.hashed() ? ", hashed" : "") << ")";
        return out.str();
      });
}

}  // namespace nexting::python
