#pragma once
// Impact traces on disk.
//
// HDF5 (as dem_run writes them): datasets /trace/t, /trace/z and, when present, /trace/v and
// /trace/F (1-D, double, SI units); root attributes mass (kg) and v0 (m/s), optional g.
//
// CSV: optional "# key=value" lines (mass, v0, g), then a header naming the columns (t and z
// required; v and F optional; any order), then one sample per line.
//
// Readers check everything a fit relies on and throw InputError naming the file, the line or
// row, the value and what is expected.

#include <optional>
#include <string>

#include "fitting/trace.hpp"

namespace gi::io {

struct TraceReadOptions {
  std::optional<double> mass;  // overrides the file's (--mass)
  std::optional<double> v0;    // overrides the file's, else v at t = 0, else dz/dt there
  std::size_t min_rows = 2;
};

fitting::Trace read_trace(const std::string& path, const TraceReadOptions& options = {});
fitting::Trace read_trace_csv(const std::string& path, const TraceReadOptions& options = {});
fitting::Trace read_trace_hdf5(const std::string& path, const TraceReadOptions& options = {});

// A trace made in memory (the Python module's arrays): v0 filled as the readers fill it when
// not given (have_v0 false), then checked as a file's is; InputError names `source` and the row.
void check_trace_arrays(fitting::Trace& trace, const std::string& source, bool have_v0,
                        const TraceReadOptions& options = {});

// Both writers replace the file atomically (complete or absent).
void write_trace_hdf5(const std::string& path, const fitting::Trace& trace);
void write_trace_csv(const std::string& path, const fitting::Trace& trace);

}  // namespace gi::io
