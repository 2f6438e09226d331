#include "crater/io/xdmf_writer.hpp"

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/files/atomic_output.hpp"
#include "crater/io/result_layout.hpp"
#include "crater/io/xdmf_views.hpp"

namespace crater::io {
namespace {

// Shortest text that reads back as the same double, independent of the C++ locale. Readers
// match a grid to a requested time by exact equality, so times must round-trip.
std::string number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string xml_escape(const std::string& text) {
  std::string escaped;
  for (char c : text) {
    switch (c) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      default:
        escaped += c;
    }
  }
  return escaped;
}

// Node coordinates origin + i * cell, i = 0..cells, of one axis of a cell-centred grid.
std::string node_coordinates(double origin, double cell, int cells) {
  std::string text;
  for (int i = 0; i <= cells; ++i) {
    if (i > 0) text += ' ';
    text += number(origin + cell * static_cast<double>(i));
  }
  return text;
}

// ParaView's XDMF readers show a grid of a temporal collection only at exactly its own
// time, so grains (a few snapshots) and temperature slices (many frames) would blink in and
// out when the animation steps through the union of both. Each collection therefore lists
// every time of the union from its first frame on, holding its latest frame at or before it.
struct HeldFrame {
  double time;
  std::size_t frame;
};

std::vector<HeldFrame> hold_frames(const std::vector<double>& own, const std::vector<double>& all) {
  std::vector<HeldFrame> held;
  for (double t : all) {
    std::optional<std::size_t> latest;
    for (std::size_t k = 0; k < own.size(); ++k) {
      if (own[k] <= t && (!latest || own[k] >= own[*latest])) latest = k;
    }
    if (latest) held.push_back({t, *latest});
  }
  return held;
}

class XdmfText {
 public:
  explicit XdmfText(const std::string& h5_name) : h5_name_(xml_escape(h5_name)) {}

  std::ostringstream& line(int indent) {
    out_ << std::string(static_cast<std::size_t>(indent), ' ');
    return out_;
  }

  // A DataItem reading a whole dataset of the .h5 (Int or Float, Precision bytes).
  void hdf_item(const std::string& dataset, const std::string& dims, const char* number_type,
                int precision, int indent) {
    line(indent) << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << number_type
                 << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << h5_name_ << ":"
                 << dataset << "</DataItem>\n";
  }

  void xml_item(const std::string& values, std::size_t count, int indent) {
    line(indent) << "<DataItem Dimensions=\"" << count
                 << "\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << values
                 << "</DataItem>\n";
  }

  std::string str() const { return out_.str(); }

 private:
  std::string h5_name_;
  std::ostringstream out_;
};

void write_grain_grid(XdmfText& x, const HeldFrame& held, std::size_t n) {
  const std::string count = std::to_string(n);
  x.line(6) << "<Grid Name=\"grains\" GridType=\"Uniform\">\n";
  x.line(8) << "<Time Value=\"" << number(held.time) << "\"/>\n";
  x.line(8) << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
            << "\" NodesPerElement=\"1\">\n";
  x.hdf_item(kXdmfGrainIndexPath, count, "Int", 8, 10);
  x.line(8) << "</Topology>\n";
  x.line(8) << "<Geometry GeometryType=\"XYZ\">\n";
  x.hdf_item(xdmf_grain_view_path(held.frame, "position"), count + " 3", "Float", 8, 10);
  x.line(8) << "</Geometry>\n";
  x.line(8) << "<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
  x.hdf_item(xdmf_grain_view_path(held.frame, "velocity"), count + " 3", "Float", 8, 10);
  x.line(8) << "</Attribute>\n";
  x.line(8) << "<Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n";
  x.hdf_item("/particles/bed/radius", count, "Float", 8, 10);
  x.line(8) << "</Attribute>\n";
  x.line(8) << "<Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n";
  x.hdf_item("/particles/bed/id", count, "Int", 8, 10);
  x.line(8) << "</Attribute>\n";
  x.line(6) << "</Grid>\n";
}

// A slice is a 3D rectilinear grid one cell thick in z (the binning slab about plane_z), so
// ParaView shows it at its true place in the bed's frame.
void write_temperature_grid(XdmfText& x, const HeldFrame& held, const TemperatureSlices& t,
                            bool with_counts) {
  const Grid2D& g = t.grid;
  const std::string cells = "1 " + std::to_string(g.ny) + " " + std::to_string(g.nx);
  x.line(6) << "<Grid Name=\"granular_temperature\" GridType=\"Uniform\">\n";
  x.line(8) << "<Time Value=\"" << number(held.time) << "\"/>\n";
  x.line(8) << "<Topology TopologyType=\"3DRectMesh\" Dimensions=\"2 " << g.ny + 1 << " "
            << g.nx + 1 << "\"/>\n";
  x.line(8) << "<Geometry GeometryType=\"VXVYVZ\">\n";
  x.xml_item(node_coordinates(g.origin_u, g.cell, g.nx), static_cast<std::size_t>(g.nx) + 1, 10);
  x.xml_item(node_coordinates(g.origin_v, g.cell, g.ny), static_cast<std::size_t>(g.ny) + 1, 10);
  x.xml_item(node_coordinates(t.plane_z - 0.5 * g.cell, g.cell, 1), 2, 10);
  x.line(8) << "</Geometry>\n";
  x.line(8) << "<Attribute Name=\"theta\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
  x.hdf_item(xdmf_temperature_view_path(held.frame, "theta"), cells, "Float", 8, 10);
  x.line(8) << "</Attribute>\n";
  if (with_counts) {
    x.line(8) << "<Attribute Name=\"grain_count\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
    x.hdf_item(xdmf_temperature_view_path(held.frame, "grain_count"), cells, "Int", 4, 10);
    x.line(8) << "</Attribute>\n";
  }
  x.line(6) << "</Grid>\n";
}

void open_collection(XdmfText& x, const char* name) {
  x.line(4) << "<Grid Name=\"" << name
            << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
}

std::string build_xdmf(const std::string& h5_name, const RunResult& result,
                       const ResultLayout& layout) {
  const bool grains = xdmf_shows_grains(layout);
  const bool temperature = xdmf_shows_temperature(result, layout);
  std::vector<double> grain_times;
  for (const GrainFrame& frame : layout.grain_frames) {
    grain_times.push_back(result.snapshots[frame.snapshot].time);
  }
  std::vector<double> all_times;
  if (grains) all_times = grain_times;
  if (temperature) {
    all_times.insert(all_times.end(), result.temperature.time.begin(),
                     result.temperature.time.end());
  }
  std::sort(all_times.begin(), all_times.end());
  all_times.erase(std::unique(all_times.begin(), all_times.end()), all_times.end());

  XdmfText x(h5_name);
  x.line(0) << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
  x.line(0) << "<!-- Written by crater beside " << xml_escape(h5_name)
            << " (H5MD); the /xdmf datasets it reads are views of the H5MD series. Each "
               "collection repeats its latest frame at the other collection's times. -->\n";
  x.line(0) << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n";
  x.line(2) << "<Domain>\n";
  if (grains) {
    open_collection(x, "grains");
    for (const HeldFrame& held : hold_frames(grain_times, all_times)) {
      write_grain_grid(x, held, layout.grains);
    }
    x.line(4) << "</Grid>\n";
  }
  if (temperature) {
    open_collection(x, "granular_temperature");
    for (const HeldFrame& held : hold_frames(result.temperature.time, all_times)) {
      write_temperature_grid(x, held, result.temperature, layout.temperature_counts);
    }
    x.line(4) << "</Grid>\n";
  }
  x.line(2) << "</Domain>\n";
  x.line(0) << "</Xdmf>\n";
  return x.str();
}

}  // namespace

std::filesystem::path xdmf_path_for(const std::filesystem::path& h5_path) {
  std::filesystem::path path = h5_path;
  return path.replace_extension(".xmf");
}

void write_result_xdmf(const std::filesystem::path& h5_path, const crater::RunResult& result) {
  const std::string text =
      build_xdmf(h5_path.filename().string(), result, plan_result_layout(result));
  const std::filesystem::path path = xdmf_path_for(h5_path);
  AtomicOutput output(path);
  {
    std::ofstream file(output.temporary_path(), std::ios::binary | std::ios::trunc);
    file << text;
    file.close();
    if (!file) throw std::runtime_error("cannot write XDMF sidecar '" + path.string() + "'");
  }
  output.commit();
}

}  // namespace crater::io
