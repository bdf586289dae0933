#include "client/render/building_mesh.h"

#include <cstdint>

namespace smoke::render {
namespace {

// One slice of faces: the cells of padded layer `layer` along `axis` whose face towards `sign`
// is drawn, as kind + 1 (0: none), over the slice's (u, v) padded coordinates.
struct Slice {
  int axis = 0;
  int sign = 1;
  int u_axis = 1;
  int v_axis = 2;
  int nu = 0;  // padded extents
  int nv = 0;
  std::vector<uint8_t> code;  // nu * nv, u fastest
};

std::array<int, 3> CellOf(const Slice& s, int layer, int u, int v) {
  std::array<int, 3> c{};
  c[static_cast<size_t>(s.axis)] = layer;
  c[static_cast<size_t>(s.u_axis)] = u;
  c[static_cast<size_t>(s.v_axis)] = v;
  return c;
}

bool Exposed(const BuildingMask& mask, const Slice& s, const std::array<int, 3>& c) {
  if (!IsSolid(mask.At(c[0], c[1], c[2]))) return false;
  std::array<int, 3> n = c;
  n[static_cast<size_t>(s.axis)] += s.sign;
  const int a = s.axis;
  if (n[static_cast<size_t>(a)] < -1 ||
      n[static_cast<size_t>(a)] > mask.cells()[static_cast<size_t>(a)]) {
    return false;  // the hull's outside
  }
  if (!IsSolid(mask.At(n[0], n[1], n[2]))) return true;
  return a == 1 && s.sign > 0 && n[1] == mask.cells()[1];  // a top under the ceiling layer
}

void FillSlice(const BuildingMask& mask, int layer, Slice* s) {
  s->code.assign(static_cast<size_t>(s->nu) * static_cast<size_t>(s->nv), 0);
  for (int v = 0; v < s->nv; ++v) {
    for (int u = 0; u < s->nu; ++u) {
      const std::array<int, 3> c = CellOf(*s, layer, u - 1, v - 1);
      if (!Exposed(mask, *s, c)) continue;
      s->code[static_cast<size_t>(v) * static_cast<size_t>(s->nu) + static_cast<size_t>(u)] =
          static_cast<uint8_t>(static_cast<int>(mask.At(c[0], c[1], c[2])) + 1);
    }
  }
}

// Greedy rectangles of equal codes over the slice, each emitted as a quad and cleared.
void EmitSlice(const BuildingMask& mask, int layer, Slice* s, std::vector<BuildingQuad>* out) {
  const auto at = [s](int u, int v) -> uint8_t& {
    return s->code[static_cast<size_t>(v) * static_cast<size_t>(s->nu) + static_cast<size_t>(u)];
  };
  const float plane = mask.Edge(s->axis, s->sign > 0 ? layer + 1 : layer);
  for (int v = 0; v < s->nv; ++v) {
    for (int u = 0; u < s->nu; ++u) {
      const uint8_t code = at(u, v);
      if (code == 0) continue;
      int u_end = u + 1;
      while (u_end < s->nu && at(u_end, v) == code) ++u_end;
      int v_end = v + 1;
      const auto row_matches = [&](int row) {
        for (int x = u; x < u_end; ++x) {
          if (at(x, row) != code) return false;
        }
        return true;
      };
      while (v_end < s->nv && row_matches(v_end)) ++v_end;
      for (int row = v; row < v_end; ++row) {
        for (int x = u; x < u_end; ++x) at(x, row) = 0;
      }
      BuildingQuad quad;
      quad.kind = static_cast<CellKind>(code - 1);
      quad.face = static_cast<Face>(2 * s->axis + (s->sign > 0 ? 1 : 0));
      const auto a = static_cast<size_t>(s->axis);
      const auto ua = static_cast<size_t>(s->u_axis);
      const auto va = static_cast<size_t>(s->v_axis);
      quad.min_m[a] = quad.max_m[a] = plane;
      quad.min_m[ua] = mask.Edge(s->u_axis, u - 1);
      quad.max_m[ua] = mask.Edge(s->u_axis, u_end - 1);
      quad.min_m[va] = mask.Edge(s->v_axis, v - 1);
      quad.max_m[va] = mask.Edge(s->v_axis, v_end - 1);
      out->push_back(quad);
    }
  }
}

}  // namespace

std::vector<BuildingQuad> ExposedFaces(const BuildingMask& mask) {
  std::vector<BuildingQuad> quads;
  const std::array<int, 3>& n = mask.cells();
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Slice s;
      s.axis = axis;
      s.sign = sign;
      s.u_axis = (axis + 1) % 3;
      s.v_axis = (axis + 2) % 3;
      s.nu = n[static_cast<size_t>(s.u_axis)] + 2;
      s.nv = n[static_cast<size_t>(s.v_axis)] + 2;
      for (int layer = -1; layer <= n[static_cast<size_t>(axis)]; ++layer) {
        FillSlice(mask, layer, &s);
        EmitSlice(mask, layer, &s, &quads);
      }
    }
  }
  return quads;
}

}  // namespace smoke::render
