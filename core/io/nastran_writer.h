// Nastran bulk data writer (docs/formats.md): a ShellMesh as GRID / CTRIA3 / CQUAD4 cards.
//
// Output: a `$` header comment, `BEGIN BULK`, one GRID per node (node order, ID = node tag,
// CP/CD blank = basic system), one CTRIA3 / CQUAD4 per element (element order, EID = element
// tag, PID from NastranPropertyIds), `ENDDATA`. All cards use the requested field format:
// - kLargeField (the default): `GRID*` etc., 16-column fields, `*` continuation lines with
//   blank (implicit) markers. A real is written in the shortest form that reads back to the
//   same double when that fits 16 columns (most model coordinates: 1.5, 0.1, 123.456), else
//   with the most significant digits that fit (worst case, negative values): 14 significant
//   digits for 0.1 <= |x| < 1e14 (relative error <= 5e-14), 12 for 1e-9 <= |x| < 0.1, at
//   least 10 for any double (relative error <= 5e-10). See FormatNastranReal.
// - kSmallField: 8-column fields; reals keep >= 6 significant digits for 0.1 <= |x| < 1e6
//   (relative error <= 5e-6) and >= 2 for any double (<= 5e-2 with a 3-digit exponent).
//   Lossy: for legacy tools only.
//   (In both fixed widths, a value that rounding would carry past DBL_MAX is truncated toward
//   zero instead: relative error below 10^(1-p) for p kept digits.)
// - kFreeField: comma separated, the shortest exact form (bit-exact round trip). Note that
//   some solvers truncate free-field values to 8 or 16 characters: use kLargeField for solvers.
//
// Node and element ids must be in [1, 99999999] (Nastran's limit, which also keeps every id
// within an 8-column field) and unique; an element must not repeat a node (the reader rejects
// such cards). Coordinates must be finite. Errors are
// InvalidArgumentError naming the node / element; all checks run before any output, so a
// rejected mesh writes nothing.
#pragma once

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth {

enum class NastranFormat { kSmallField, kLargeField, kFreeField };

inline constexpr NastranFormat kDefaultNastranFormat = NastranFormat::kLargeField;
inline constexpr int64_t kMaxNastranId = 99999999;

// PID per element (#E). Rule: element_face f >= 1 keeps PID = f. Faces <= 0 (invalid as a
// Nastran PID) map above every positive face: with M = max(0, largest positive face),
// PID = M + 1 - f, i.e. face 0 -> M+1, face -1 -> M+2, ... (injective, deterministic, does not
// collide with kept PIDs). InvalidArgumentError when a PID would exceed kMaxNastranId or the
// mesh arrays are inconsistent.
absl::StatusOr<std::vector<int>> NastranPropertyIds(const ShellMesh& mesh);

// Formats `value` as a Nastran real in at most `width` characters (width >= 8; 0 = no limit):
// the shortest decimal that round-trips to `value` when it fits, else the one with the most
// significant digits that fits (correctly rounded). Forms: "1.5", ".001", "-12.", "1.5-7",
// "1.+20" (exponent without E). Always contains a '.'. `value` must be finite.
std::string FormatNastranReal(double value, int width);

// Writes `mesh` to `out` in `format`. Checks everything first (ids, PIDs, node references,
// finite coordinates), then writes; returns DataLossError if the stream fails.
absl::Status WriteNastran(const ShellMesh& mesh, std::ostream& out,
                          NastranFormat format = kDefaultNastranFormat);

// Writes to `path` via a temporary file in the same folder renamed over `path` on success, so
// a failed write never leaves a partial file at `path` (the temporary is removed).
absl::Status WriteNastranFile(const ShellMesh& mesh, const std::filesystem::path& path,
                              NastranFormat format = kDefaultNastranFormat);

}  // namespace shellsmooth
