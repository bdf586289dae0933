#include "codec/field_codec.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "codec/byte_io.h"

// Pipelines:
//   FieldEncoder::Encode  CheckInput -> MeanCodedCells (the lod lattice) -> Quantise (clamp,
//                         round) -> WritePayload (differences along the scan, byte planes) -> zstd
//   FieldDecoder::Decode  format check -> ReadFieldGeometry -> zstd within the bound ->
//                         ReadPayload (planes, running sum) -> Dequantise
namespace smoke::codec {
namespace {

int CeilDiv(int n, int f) { return (n + f - 1) / f; }

double Levels(int bits) { return std::ldexp(1.0, bits) - 1.0; }

// The coded cells of `in` at `lod`: the mean of the grid cells each covers, x fastest.
void MeanCodedCells(const FieldInput& in, int lod, std::vector<float>* out) {
  const int f = 1 << lod;
  const int cx = CeilDiv(in.nx, f), cy = CeilDiv(in.ny, f), cz = CeilDiv(in.nz, f);
  std::vector<double> sum(static_cast<size_t>(cx) * cy * cz, 0.0);
  std::vector<int> cells(sum.size(), 0);
  size_t n = 0;
  for (int z = 0; z < in.nz; ++z) {
    for (int y = 0; y < in.ny; ++y) {
      for (int x = 0; x < in.nx; ++x, ++n) {
        const size_t c = (static_cast<size_t>(z / f) * cy + y / f) * cx + x / f;
        const double v = static_cast<double>(in.values[n]);
        sum[c] += std::isnan(v) ? 0.0 : v;  // NaN counts as the lower bound below
        ++cells[c];
      }
    }
  }
  out->resize(sum.size());
  for (size_t c = 0; c < sum.size(); ++c) {
    (*out)[c] = static_cast<float>(sum[c] / std::max(1, cells[c]));
  }
}

void Quantise(const std::vector<float>& coded, const FieldEncoderOptions& o,
              std::vector<uint16_t>* codes) {
  const double levels = Levels(o.bits);
  codes->resize(coded.size());
  for (size_t c = 0; c < coded.size(); ++c) {
    const double v = std::clamp(static_cast<double>(coded[c]), o.min, o.max);
    (*codes)[c] = static_cast<uint16_t>(std::lround((v - o.min) / (o.max - o.min) * levels));
  }
}

// Each code less the previous one (modulo 2^bits) as `bits / 8` byte planes.
void WritePayload(const std::vector<uint16_t>& codes, int bits, std::string* raw) {
  const int width = bits / 8;
  const uint32_t mask = (uint32_t{1} << bits) - 1;
  std::vector<uint16_t> diffs(codes.size());
  uint32_t previous = 0;
  for (size_t c = 0; c < codes.size(); ++c) {
    diffs[c] = static_cast<uint16_t>((codes[c] - previous) & mask);
    previous = codes[c];
  }
  raw->assign(codes.size() * static_cast<size_t>(width), '\0');
  WritePlanes(diffs.data(), diffs.size(), width, reinterpret_cast<uint8_t*>(raw->data()));
}

absl::Status Invalid(const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat("field options.", what));
}

absl::Status CheckGeometry(const smoke::v1::EncodedField& in, const char* what,
                           const FieldDecoderLimits& limits) {
  const uint32_t dims[3] = {in.nx(), in.ny(), in.nz()};
  int64_t cells = 1;
  for (uint32_t d : dims) {
    if (d < 1 || d > static_cast<uint32_t>(limits.max_dimension)) {
      return absl::DataLossError(absl::StrCat(what, ": dimension ", d, " is not in [1, ",
                                              limits.max_dimension, "]"));
    }
    cells *= d;
  }
  if (cells > limits.max_cells) {
    return absl::ResourceExhaustedError(absl::StrCat(what, ": ", cells,
                                                     " cells exceed this decoder's limit of ",
                                                     limits.max_cells));
  }
  if (!std::isfinite(in.cell_size_m()) || !(in.cell_size_m() > 0.0)) {
    return absl::DataLossError(absl::StrCat(what, ".cell_size_m: ", in.cell_size_m(),
                                            " is not finite and > 0"));
  }
  if (in.lod() > 2) return absl::DataLossError(absl::StrCat(what, ".lod: ", in.lod(), " is not in [0, 2]"));
  if (in.bits() != 8 && in.bits() != 16) {
    return absl::DataLossError(absl::StrCat(what, ".bits: ", in.bits(), " is not 8 or 16"));
  }
  if (!std::isfinite(in.min_value()) || !std::isfinite(in.max_value()) ||
      !(in.min_value() < in.max_value())) {
    return absl::DataLossError(absl::StrCat(what, ": bounds [", in.min_value(), ", ",
                                            in.max_value(), "] are not finite with min < max"));
  }
  return absl::OkStatus();
}

}  // namespace

FieldEncoderOptions SootFieldOptions(int lod) {
  FieldEncoderOptions o;
  o.min = 0.0;
  o.max = kSootMaxKgM3;
  o.lod = lod;
  return o;
}

FieldEncoderOptions TemperatureFieldOptions(int lod) {
  FieldEncoderOptions o;
  o.min = kTemperatureMinC;
  o.max = kTemperatureMaxC;
  o.lod = lod;
  return o;
}

absl::StatusOr<FieldEncoder> FieldEncoder::Create(const FieldEncoderOptions& options) {
  if (!std::isfinite(options.min) || !std::isfinite(options.max) || !(options.min < options.max)) {
    return Invalid(absl::StrCat("min, max: [", options.min, ", ", options.max,
                                "] are not finite with min < max"));
  }
  if (options.bits != 8 && options.bits != 16) {
    return Invalid(absl::StrCat("bits: ", options.bits, " is not 8 or 16"));
  }
  if (options.lod < 0 || options.lod > 2) {
    return Invalid(absl::StrCat("lod: ", options.lod, " is not in [0, 2]"));
  }
  return FieldEncoder(options);
}

absl::Status FieldEncoder::Encode(const FieldInput& input, smoke::v1::EncodedField* out) {
  const int64_t cells = int64_t{input.nx} * input.ny * input.nz;
  if (!(input.cell_size_m > 0.0) || !std::isfinite(input.cell_size_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat("field.cell_size_m: ", input.cell_size_m, " is not finite and > 0"));
  }
  if (input.nx < 1 || input.ny < 1 || input.nz < 1 ||
      static_cast<size_t>(cells) != input.values.size()) {
    return absl::InvalidArgumentError(absl::StrCat("field.values: ", input.values.size(),
                                                   " values for ", input.nx, " x ", input.ny,
                                                   " x ", input.nz, " cells"));
  }
  MeanCodedCells(input, options_.lod, &coded_);
  Quantise(coded_, options_, &codes_);
  WritePayload(codes_, options_.bits, &raw_);
  out->Clear();
  if (absl::Status s = zstd_.Compress(raw_, out->mutable_payload()); !s.ok()) return s;
  out->set_format_version(kFieldFormatVersion);
  out->set_nx(static_cast<uint32_t>(input.nx));
  out->set_ny(static_cast<uint32_t>(input.ny));
  out->set_nz(static_cast<uint32_t>(input.nz));
  out->set_lod(static_cast<uint32_t>(options_.lod));
  out->set_cell_size_m(input.cell_size_m);
  out->set_min_value(options_.min);
  out->set_max_value(options_.max);
  out->set_bits(static_cast<uint32_t>(options_.bits));
  out->set_max_abs_error((options_.max - options_.min) / (2.0 * Levels(options_.bits)));
  return absl::OkStatus();
}

absl::Status FieldDecoder::Decode(const smoke::v1::EncodedField& in, const char* what,
                                  DecodedField* out) {
  if (in.format_version() != kFieldFormatVersion) {
    return absl::UnimplementedError(absl::StrCat(what, ".format_version: ", in.format_version(),
                                                 " is not supported (this decoder reads ",
                                                 kFieldFormatVersion, ")"));
  }
  if (absl::Status s = CheckGeometry(in, what, limits_); !s.ok()) return s;
  const int lod = static_cast<int>(in.lod());
  const int f = 1 << lod;
  const std::array<int, 3> size = {CeilDiv(static_cast<int>(in.nx()), f),
                                   CeilDiv(static_cast<int>(in.ny()), f),
                                   CeilDiv(static_cast<int>(in.nz()), f)};
  const size_t n = static_cast<size_t>(size[0]) * size[1] * size[2];
  const int width = static_cast<int>(in.bits()) / 8;
  if (absl::Status s = zstd_.Decompress(in.payload(), n * static_cast<size_t>(width), &raw_);
      !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(what, " payload: ", s.message()));
  }
  if (raw_.size() != n * static_cast<size_t>(width)) {
    return absl::DataLossError(absl::StrCat(what, " payload: ", raw_.size(), " bytes, expected ",
                                            n * static_cast<size_t>(width)));
  }
  const uint32_t mask = (uint32_t{1} << in.bits()) - 1;
  const double step = (in.max_value() - in.min_value()) / Levels(static_cast<int>(in.bits()));
  out->values.resize(n);
  uint32_t code = 0;
  const auto* planes = reinterpret_cast<const uint8_t*>(raw_.data());
  for (size_t c = 0; c < n; ++c) {
    code = (code + static_cast<uint32_t>(ReadPlaneValue(planes, n, width, c))) & mask;
    out->values[c] = static_cast<float>(in.min_value() + code * step);
  }
  out->nx = static_cast<int>(in.nx());
  out->ny = static_cast<int>(in.ny());
  out->nz = static_cast<int>(in.nz());
  out->cell_size_m = in.cell_size_m();
  out->lod = lod;
  out->size = size;
  out->min = in.min_value();
  out->max = in.max_value();
  out->bits = static_cast<int>(in.bits());
  out->max_abs_error = in.max_abs_error();
  return absl::OkStatus();
}

}  // namespace smoke::codec
