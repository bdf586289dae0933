// CellMap: the room discretised into cubic cells, each solid (wall, obstacle), open (an open
// opening to the outside) or free (air the smoke may occupy), and the spaces of a building.
//
// Spaces (Room.spaces in scenario.proto). Every cell whose centre lies in a space's box belongs
// to that space (the first listed where boxes overlap) and is free unless an obstacle covers it;
// the cells of no space are solid (the inner walls), except the cells of an internal opening,
// which are free while it is open and belong to no space. A room without spaces is one space
// that holds every interior cell.
//
// Layout. The interior of an nx x ny x nz room is surrounded by a halo of kHalo cells on every
// side, so that any sample up to kHalo cells away from a free cell reads a valid cell without a
// bounds check. The first halo layer is the wall: solid, or open where an open opening covers
// it. The outer halo layers repeat the wall layer outwards, so beyond an open door lies open
// "outside", beyond a wall more wall. Cells are stored x fastest, then y, then z:
//   index(i, j, k) = (i + kHalo) + stride_y * (j + kHalo) + stride_z * (k + kHalo)
// with i, j, k interior coordinates in [-kHalo, n + kHalo). Positions are metres in the room
// frame (y up, interior [0, size]); cell (i, j, k) spans [i h, (i + 1) h) on x, and so on.
//
// Thread-safety: const methods may be called concurrently; SetOpening must not race with them.
#ifndef SMOKE_SERVER_SIM_CELL_MAP_H_
#define SMOKE_SERVER_SIM_CELL_MAP_H_

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include "absl/strings/string_view.h"
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::sim {

enum class CellType : uint8_t { kFree = 0, kSolid = 1, kOpen = 2 };

// Interior cell coordinates; may lie in the halo (negative or >= n).
struct CellCoord {
  int i = 0;
  int j = 0;
  int k = 0;
  friend bool operator==(const CellCoord&, const CellCoord&) = default;
};

class CellMap {
 public:
  // Cells of halo around the interior: the longest sample reaches 3 cells.
  static constexpr int kHalo = 3;
  // Largest interior grid accepted (cells); rooms beyond it are rejected at validation.
  static constexpr int64_t kMaxInteriorCells = int64_t{8} << 20;  // 8,388,608

  // Discretises `room`. Fails with InvalidArgument (field path in the message) when the room's
  // sizes are not finite and positive, the grid exceeds kMaxInteriorCells, there are more than
  // kMaxSpaces spaces or one covers no cell centre, an opening does not cover a cell centre on
  // its wall, or an internal opening holds no inner-wall cell or joins fewer than two spaces.
  // Other room checks live in the scenario validator.
  static absl::StatusOr<CellMap> Build(const smoke::v1::Room& room);

  static constexpr int kMaxSpaces = 64;

  // Cells along an extent: floor(extent / cell), at least 1, where an extent within 0.001 of a
  // cell of a whole number of cells rounds to it (4.0 m / 0.125 m is 32 cells despite rounding).
  // Returned as a double so that huge rooms can be checked against kMaxInteriorCells without
  // overflow. The one rule Build and the scenario validator share.
  static double CellsAlong(double extent_m, double cell_m);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  float cell_size_m() const { return cell_size_m_; }
  int64_t interior_cells() const { return int64_t{nx_} * ny_ * nz_; }

  // Padded storage extents and strides (see Layout above).
  int padded_x() const { return nx_ + 2 * kHalo; }
  int padded_y() const { return ny_ + 2 * kHalo; }
  int padded_z() const { return nz_ + 2 * kHalo; }
  int64_t stride_y() const { return padded_x(); }
  int64_t stride_z() const { return int64_t{padded_x()} * padded_y(); }
  int64_t padded_cells() const { return stride_z() * padded_z(); }

  int64_t Index(int i, int j, int k) const {
    return (i + kHalo) + stride_y() * (j + kHalo) + stride_z() * (k + kHalo);
  }
  int64_t Index(CellCoord c) const { return Index(c.i, c.j, c.k); }
  CellCoord CoordOf(int64_t index) const;

  // The cell that contains a position: floor(position * (1 / h)) on each axis. Positions outside
  // the padded grid (and NaN) are clamped to its outer layer, which is never free. Every module
  // locates particles through this one function, so that they all agree on cell boundaries.
  CellCoord CellOf(float x_m, float y_m, float z_m) const {
    return {AxisCell(x_m, nx_), AxisCell(y_m, ny_), AxisCell(z_m, nz_)};
  }
  int64_t IndexOf(float x_m, float y_m, float z_m) const { return Index(CellOf(x_m, y_m, z_m)); }
  // One axis of CellOf, for an axis with n interior cells.
  int AxisCell(float p_m, int n) const {
    const float c = std::floor(p_m * inv_cell_size_);
    if (!(c >= static_cast<float>(-kHalo))) return -kHalo;  // also NaN
    if (!(c < static_cast<float>(n + kHalo))) return n + kHalo - 1;
    return static_cast<int>(c);
  }

  CellType Type(int64_t index) const { return types_[static_cast<size_t>(index)]; }
  CellType TypeAt(float x_m, float y_m, float z_m) const { return Type(Index(CellOf(x_m, y_m, z_m))); }
  // Per padded cell, in index order.
  const std::vector<CellType>& types() const { return types_; }
  // The padded y (cell layer, 0 .. padded_y() - 1) of a padded cell index.
  int LayerOf(int64_t index) const { return static_cast<int>((index / stride_y()) % padded_y()); }
  // The free cells of each horizontal cell layer, by padded y (the halo's layers hold none).
  std::vector<uint32_t> FreeCellsPerLayer() const;

  // A space: its name and the cell layers its cells span, [j_min, j_max) in interior y.
  struct Space {
    std::string name;
    int j_min = 0;
    int j_max = 0;
  };
  const std::vector<Space>& spaces() const { return spaces_; }
  // The space of a padded cell (free or obstacle), -1 for the cells of no space (walls, the
  // halo, the cells of an internal opening).
  int SpaceOf(int64_t index) const { return space_of_[static_cast<size_t>(index)]; }
  // The space of a position (SpaceOf of its cell).
  int SpaceAt(float x_m, float y_m, float z_m) const { return SpaceOf(IndexOf(x_m, y_m, z_m)); }
  // Whether a particle may be in the cell: a free cell, or a cell of an internal opening (a
  // door that closed on the smoke in it; the particles there move out as from any cell).
  bool MayHoldParticle(int64_t index) const {
    return Type(index) == CellType::kFree ||
           std::binary_search(inner_opening_cells_.begin(), inner_opening_cells_.end(), index);
  }
  // The free cells of the room (every space).
  int64_t FreeCells() const;

  // Opens or closes the named opening. NotFound for an unknown name. Bumps version().
  absl::Status SetOpening(absl::string_view name, bool open);
  // Whether the named opening is open; NotFound for an unknown name.
  absl::StatusOr<bool> IsOpen(absl::string_view name) const;

  // Two-way flow through an open opening in a side wall: smoke leaves through the part above
  // the neutral plane, cool air comes in below it. The model has no air particles, so the
  // inflow part reads as wall (no smoke leaves there, and no sample is drawn out through it).
  // Cells of opening `index` whose centre lies below `neutral_plane_m` (room frame, metres) act
  // as wall while it is open; -infinity (the default) opens it whole. Floor and ceiling
  // openings ignore it. Bumps version() when a cell changes type.
  struct OpeningGeometry {
    std::string name;
    bool side_wall = false;  // in a wall whose v axis is the height
    bool internal = false;   // between two spaces (a box in an inner wall)
    bool open = false;
    // The spaces it joins: for an opening to the outside, the space behind it (-1 when solids
    // fill every cell behind it) and -1; for an internal one, the two spaces that adjoin the
    // most of its cells' faces.
    int space_a = -1;
    int space_b = -1;
    // The bounding box of the cells it opens (interior coordinates, inclusive; for an opening
    // to the outside, its cells in the first wall layer).
    CellCoord first_cell;
    CellCoord last_cell;
    double sill_m = 0.0;     // bottom and top of its cells (side walls, internal)
    double head_m = 0.0;
    double width_m = 0.0;    // its cells' extent along the wall (side walls, internal)
  };
  const std::vector<OpeningGeometry>& openings() const { return geometry_; }
  void SetNeutralPlane(size_t index, double neutral_plane_m);

  // The vent flow: the layer drains through the open parts of the side-wall openings at
  // `flux_m3_per_s` (what the vent passes: physics::LayerVentThroughput), and the room's gas
  // approaches them as a potential flow, u = -grad(psi): every free cell connected to an open
  // side-wall cell is a uniform share of the source, those open cells are the sink (psi = 0),
  // walls, the inflow part below the neutral plane and floor or ceiling openings are
  // impermeable. The flow is divergence-free away from the source, so it carries the layer to
  // the opening without thinning it on the way (a draw confined to the cells in front of the
  // opening emptied them faster than the model's spreading refilled them). Each free cell's
  // velocity is the mean of its two face velocities per axis (three axes), capped per axis at
  // SetOutflowSpeedCap's speed; every solver adds v dt to the moves of the particles there
  // (OutflowVelocity). The potential for a unit flux is solved (conjugate gradients, at most
  // kVentSolveMaxIterations) at the first non-zero flux after the open cells changed, and scaled
  // by the flux; a change of the field bumps flow_version() (no cell changes type). A change of the open cells clears the
  // field until the next call. Without an open side-wall cell, or at flux 0, the field is zero.
  void SetVentFlux(double flux_m3_per_s);
  // In a building the source lies where the smoke comes from: in the cells of the spaces marked
  // here (one flag per space; the spaces with a burning fire), the other connected cells only
  // pass the flow on, so a fire room's layer drains through its door and along a corridor at
  // the whole flux. Every space (the default, and a one-space room) or none connected to a sink:
  // every connected cell is a uniform share, as above. A change marks the potential stale (the
  // next non-zero SetVentFlux solves it again).
  void SetVentSourceSpaces(const std::vector<bool>& sources);
  double vent_flux_m3_per_s() const { return vent_flux_m3_per_s_; }
  static constexpr int kVentSolveMaxIterations = 2000;
  // Caps the vent flow's speed (m/s per axis) from the next SetVentFlux on. NaN or negative: 0.
  void SetOutflowSpeedCap(double max_speed_m_per_s) {
    outflow_cap_m_per_s_ = max_speed_m_per_s > 0.0 ? max_speed_m_per_s : 0.0;
  }
  // The compression flow (compression_flow.h): the velocity that drains smoke packed beyond the
  // target density, set by the Simulation from each density re-read. EnableCompressionFlow
  // makes room for it (all zero); call it before a solver is built, so that the solver lays out
  // its buffers for a cell flow. SetCompressionFlow takes 3 floats per padded cell (m/s; a
  // vector of another length is ignored) and bumps flow_version(), not version(): no cell
  // changed type.
  void EnableCompressionFlow();
  bool has_compression_flow() const { return !compression_flow_.empty(); }
  void SetCompressionFlow(const std::vector<float>& velocity);

  // Whether any cell can carry a flow velocity (the room has a side-wall opening, or the
  // compression flow is enabled).
  bool has_outflow() const { return !outflow_.empty(); }
  // The cell's flow velocity, m/s per axis (x, y, z): the vent flow plus the compression flow,
  // capped per axis at SetOutflowSpeedCap's speed; 0 outside the free cells. Every solver adds
  // v dt to the moves of the particles there. Only when has_outflow().
  const float* OutflowVelocity(int64_t index) const {
    return outflow_.data() + 3 * static_cast<size_t>(index);
  }
  // Incremented whenever OutflowVelocity or CeilingJetVelocity changes (with or without a change
  // of cell type), so that a solver that copies the fields (the GPU's) knows when to copy them
  // again; version() alone would make the CPU solver rebuild its grid for a flow change.
  uint64_t flow_version() const { return flow_version_; }

  // The ceiling jet: a plume that reaches the ceiling turns there into a radial jet that runs at
  // 1-3 m/s (physics::CeilingJetVelocityMPerS), far faster than the model's own spreading, so
  // smoke would otherwise pile up under the impingement point and spread down round the plume.
  // A source is a burning fire whose plume reaches the ceiling: its axis (x, z), its heat release
  // rate and the ceiling's height above the fuel. The free cells whose centre lies within the
  // jet's thickness d = physics::kCeilingJetThicknessOfHeight x H below the ceiling carry the
  // velocity U(r) (1 - depth / d) radially outward from each source's axis (a linear profile
  // across the jet; summed over the sources), capped at `max_speed_m_per_s` per axis. Every
  // solver adds (v dt) / max(1, count / rho0) x heat to the moves of the particles there (in
  // the source's space only, under its ceiling: the walls round the space stop the jet): the jet
  // carries a volume flux (the particles of a packed cell each move less) of fresh plume gas (a
  // particle that has cooled no longer belongs to it).
  struct CeilingJetSource {
    double x_m = 0.0;
    double z_m = 0.0;
    double hrr_kw = 0.0;
    double height_m = 0.0;  // ceiling above the fuel
    int space = 0;  // the jet runs under this space's ceiling, in its cells only
    friend bool operator==(const CeilingJetSource&, const CeilingJetSource&) = default;
  };
  // Makes room for the field (all zero). Call before a solver is built, so that it can lay out
  // its buffers for it; a map without it ignores SetCeilingJets.
  void EnableCeilingJets();
  bool has_ceiling_jet() const { return !jet_.empty(); }
  // Sets the field from `sources`. Bumps flow_version() when it changes (the same sources again
  // change nothing).
  void SetCeilingJets(const std::vector<CeilingJetSource>& sources, double max_speed_m_per_s);
  // The jet velocity of a padded cell, m/s along x and z (two floats); 0 outside the jet. Only
  // when has_ceiling_jet().
  const float* CeilingJetVelocity(int64_t index) const {
    return jet_.data() + 2 * static_cast<size_t>(index);
  }

  // Incremented whenever a cell changes type, so that solvers can refresh derived data.
  uint64_t version() const { return version_; }

 private:
  struct OpeningCells {
    std::string name;
    bool open = false;
    std::vector<int64_t> wall_cells;  // indices of the cells in every halo layer it covers
    std::vector<int> wall_cell_y;     // each one's interior y index
    int inflow_below_j = -1;          // cells with y index below this act as wall while open
    double neutral_plane_m = -std::numeric_limits<double>::infinity();
    bool side_wall = false;
    bool internal = false;  // its cells are inner-wall cells: free while open, else solid
  };

  CellMap() = default;
  // Build's parts: the spaces' cells (or the one implicit space), the obstacles, an opening to
  // the outside (its wall cells in every halo layer) and an internal one.
  absl::Status MarkSpaces(const smoke::v1::Room& room);
  void MarkObstacles(const smoke::v1::Room& room);
  absl::Status AddWallOpening(const smoke::v1::Opening& op, int index);
  absl::Status AddInternalOpening(const smoke::v1::Opening& op, int index);
  // Sets the opening's cell types; marks the vent flow's potential stale and clears the field
  // when a type changed.
  void ApplyOpening(const OpeningCells& opening);
  // Sets geometry's first_cell and last_cell from the opening's cells.
  void SetCellBox(const OpeningCells& cells, OpeningGeometry* geometry) const;
  // The unit-flux potential of the vent flow for the present cell types (SetVentFlux).
  void SolveVentPotential();
  // Allocates the flow fields (all zero).
  void EnableFlow();
  // outflow_ = the vent flow + the compression flow, capped; bumps flow_version_.
  void ComposeFlow();

  int nx_ = 0;
  int ny_ = 0;
  int nz_ = 0;
  float cell_size_m_ = 0.0f;
  float inv_cell_size_ = 0.0f;
  std::vector<CellType> types_;
  std::vector<int8_t> space_of_;  // per padded cell: its space, -1 for none
  std::vector<Space> spaces_;
  std::vector<int64_t> inner_opening_cells_;  // the internal openings' cells, sorted
  std::vector<float> outflow_;  // 3 per padded cell when has_outflow(): the composed flow
  std::vector<float> vent_flow_;         // its parts, as outflow_
  std::vector<float> compression_flow_;  // empty unless EnableCompressionFlow
  bool has_side_wall_opening_ = false;
  uint64_t flow_version_ = 0;
  double outflow_cap_m_per_s_ = std::numeric_limits<double>::infinity();
  std::vector<double> vent_potential_;  // unit-flux psi per padded cell (empty: none)
  std::vector<bool> vent_sources_;      // per space (empty: every space)
  bool vent_potential_stale_ = true;
  double vent_flux_m3_per_s_ = 0.0;
  std::vector<float> jet_;      // 2 per padded cell when has_ceiling_jet()
  std::vector<CeilingJetSource> jet_sources_;
  double jet_max_speed_m_per_s_ = 0.0;
  std::vector<OpeningCells> openings_;
  std::vector<OpeningGeometry> geometry_;  // parallel to openings_
  uint64_t version_ = 0;
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_CELL_MAP_H_
