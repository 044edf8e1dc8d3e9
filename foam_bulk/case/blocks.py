"""Silo geometry, the block layer: quads of the half section, hexahedral blocks, patches.

Layers (in the manner of classy_blocks): the parameters (:mod:`foam_bulk.case.geometry`)
-> blocks and patches (this module) -> the dictionary.

:func:`section` cuts the silo's half section (the r-z plane, r from the axis to the wall,
z up from the outlet) into :class:`Quad` pieces that know their cell counts, gradings and
which patch each side belongs to; :func:`extrude` turns the quads into 3-D hexahedral
:class:`BlockMesh` blocks, either as a wedge about the z axis (``axisymmetric``) or as a
slab one cell thick (``plane``, a slot silo). :meth:`BlockMesh.as_dict` gives the entries
of ``system/blockMeshDict`` for foamlib to write; :meth:`BlockMesh.summary` and
:meth:`BlockMesh.vtk` are the debug views (read them when blockMesh fails).

Coordinates: z is vertical (gravity along -z), the outlet is at z = 0, the top at
z = height. The radial (plane: horizontal) direction is x; y is out of the plane. The
wedge's out-of-plane velocity component is therefore U_y.

Patches: ``wall``, ``top``, ``outlet``, ``front``, ``back``, ``axis``. In the wedge the
axis is collapsed to a line (its faces have no area and blockMesh drops them: the patch
is kept, empty, so that every field file can name it); in the plane silo ``axis`` is the
symmetry plane x = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from foam_bulk.case.geometry import MeshCounts, Shape, SiloGeometry, flat_bottom_zone

__all__ = [
    "PATCHES",
    "BlockMesh",
    "Hex",
    "Quad",
    "extrude",
    "outlet_cells",
    "section",
    "transition_arc_point",
]

#: patch name -> (blockMesh type for the wedge, type for the plane silo)
PATCHES: dict[str, tuple[str, str]] = {
    "wall": ("wall", "wall"),
    "top": ("patch", "patch"),
    "outlet": ("patch", "patch"),
    "front": ("wedge", "empty"),
    "back": ("wedge", "empty"),
    "axis": ("empty", "symmetryPlane"),
}

Point2 = tuple[float, float]
Point3 = tuple[float, float, float]
Side = Literal["inner", "outer", "bottom", "top"]

_DIGITS = 9  # vertex coordinates are rounded to 1 nm


@dataclass(frozen=True)
class Quad:
    """A four-sided piece of the half section, meshed as one block.

    ``corners`` in the r-z plane, in the order bottom-inner, bottom-outer, top-outer,
    top-inner. ``cells`` is (radial, vertical); ``grading`` the blockMesh expansion ratio
    (last cell over first cell) along each of them. ``patches`` names the patch of each
    side that is on the boundary. ``outer_arc`` is a point of the outer side when that side
    is a circular arc (the rounded transition), else None.
    """

    name: str
    corners: tuple[Point2, Point2, Point2, Point2]
    cells: tuple[int, int]
    grading: tuple[float, float]
    patches: dict[Side, str] = field(default_factory=dict)
    outer_arc: Point2 | None = None


@dataclass(frozen=True)
class Hex:
    """One blockMesh block: 8 vertex indices, cells (n1, n2, n3), simpleGrading."""

    name: str
    vertices: tuple[int, int, int, int, int, int, int, int]
    cells: tuple[int, int, int]
    grading: tuple[float, float, float]


# Faces of a hex in OpenFOAM's local numbering (outward normals), by side.
_HEX_FACES: dict[str, tuple[int, int, int, int]] = {
    "inner": (0, 4, 7, 3),
    "outer": (1, 2, 6, 5),
    "front": (0, 1, 5, 4),
    "back": (3, 7, 6, 2),
    "bottom": (0, 3, 2, 1),
    "top": (4, 5, 6, 7),
}


@dataclass
class BlockMesh:
    """Vertices, blocks, curved edges and patch faces: what ``system/blockMeshDict`` holds.

    ``arcs`` are the circular edges: (start vertex, end vertex, a point on the arc).
    """

    shape: Shape
    vertices: list[Point3]
    blocks: list[Hex]
    patches: dict[str, list[tuple[int, int, int, int]]]
    arcs: list[tuple[int, int, Point3]] = field(default_factory=list)

    def patch_type(self, name: str) -> str:
        """blockMesh patch type of a patch in this mesh's shape."""
        wedge, plane = PATCHES[name]
        return wedge if self.shape == "axisymmetric" else plane

    @property
    def cells(self) -> int:
        """Number of cells blockMesh will make."""
        return sum(h.cells[0] * h.cells[1] * h.cells[2] for h in self.blocks)

    def as_dict(self) -> dict[str, Any]:
        """The blockMeshDict entries (scale, vertices, blocks, edges, boundary, ...)."""
        blocks: list[Any] = []
        for h in self.blocks:
            blocks += ["hex", list(h.vertices), list(h.cells), "simpleGrading", list(h.grading)]
        boundary = [
            (name, {"type": self.patch_type(name), "faces": [list(f) for f in faces]})
            for name, faces in self.patches.items()
        ]
        edges: list[Any] = []
        for a, b, mid in self.arcs:
            edges += ["arc", a, b, list(mid)]
        return {
            "scale": 1,
            "vertices": [list(v) for v in self.vertices],
            "blocks": blocks,
            "edges": edges,
            "boundary": boundary,
            "mergePatchPairs": [],
        }

    def summary(self) -> str:
        """A readable account of the vertices, blocks and patches (for a failing blockMesh)."""
        lines = [f"# blockMesh blocks of a {self.shape} silo: {self.cells} cells", "", "vertices"]
        lines += [
            f"  {i:3d}  ({x:.6f} {y:.6f} {z:.6f})" for i, (x, y, z) in enumerate(self.vertices)
        ]
        lines += ["", "blocks"]
        for h in self.blocks:
            lines.append(f"  {h.name:14s} hex {h.vertices} cells {h.cells} grading {h.grading}")
        if self.arcs:
            lines += ["", "edges"]
            lines += [
                f"  arc {a} {b} through ({x:.6f} {y:.6f} {z:.6f})" for a, b, (x, y, z) in self.arcs
            ]
        lines += ["", "patches"]
        for name, faces in self.patches.items():
            lines.append(f"  {name:8s} {self.patch_type(name):14s} {len(faces)} faces {faces}")
        return "\n".join(lines) + "\n"

    def vtk(self) -> str:
        """The blocks as a legacy-VTK unstructured grid of hexahedra (open it in ParaView)."""
        out = [
            "# vtk DataFile Version 3.0",
            f"foam-bulk blockMesh blocks ({self.shape})",
            "ASCII",
            "DATASET UNSTRUCTURED_GRID",
            f"POINTS {len(self.vertices)} double",
        ]
        out += [f"{x:.9g} {y:.9g} {z:.9g}" for x, y, z in self.vertices]
        out.append(f"CELLS {len(self.blocks)} {9 * len(self.blocks)}")
        out += ["8 " + " ".join(str(v) for v in h.vertices) for h in self.blocks]
        out.append(f"CELL_TYPES {len(self.blocks)}")
        out += ["12"] * len(self.blocks)
        out += [f"CELL_DATA {len(self.blocks)}", "SCALARS block int 1", "LOOKUP_TABLE default"]
        out += [str(i) for i in range(len(self.blocks))]
        return "\n".join(out) + "\n"


def transition_arc_point(geometry: SiloGeometry) -> Point2:
    """The rounded transition's midpoint in the r-z plane [m] (the arc's point for blockMesh).

    The arc's centre lies R in from the shaft wall at the height where the arc meets the
    shaft; the midpoint is R from it along the bisector of the wall's turn (alpha/2 below
    the horizontal).
    """
    g = geometry
    half = math.radians(g.hopper_half_angle_deg) / 2
    r_c, z_c = g.radius - g.transition_radius, g.transition_zone[1]
    return r_c + g.transition_radius * math.cos(half), z_c - g.transition_radius * math.sin(half)


def section(geometry: SiloGeometry, counts: MeshCounts) -> list[Quad]:
    """Cut the half section into quads: lower zone (hopper or flat-bottom zone) and shaft.

    With a hopper, one column of quads runs from the axis to the wall, the hopper's bottom
    side is the outlet; a rounded transition (``transition_radius`` > 0) is a third quad
    between them whose wall side is a circular arc. With a flat bottom the section has two
    columns, split at the outlet's edge: the inner one ends in the outlet, the outer one in
    the bottom wall.
    """
    if not geometry.flat_bottom:
        return _hopper_section(geometry, counts)
    return _flat_section(geometry, counts)


def _hopper_section(g: SiloGeometry, c: MeshCounts) -> list[Quad]:
    r_wall, r_out, h_total = g.radius, g.outlet_radius, g.height
    radial_ratio = 1.0 / c.wall_grading  # last (wall) cell over first (axis) cell
    # blockMesh's ratio is last/first cell along the edge; vertical edges run upwards, so
    # a lower zone finer at the outlet has last/first = outlet_grading.
    lower_ratio = c.outlet_grading
    z_low, z_high = g.transition_zone
    alpha = math.radians(g.hopper_half_angle_deg)
    r_low = r_wall - g.transition_tangent * math.sin(alpha)
    quads = [
        Quad(
            "hopper",
            ((0.0, 0.0), (r_out, 0.0), (r_low, z_low), (0.0, z_low)),
            (c.cells_radial, c.cells_lower),
            (radial_ratio, lower_ratio),
            {"inner": "axis", "outer": "wall", "bottom": "outlet"},
        )
    ]
    if g.transition_tangent > 0:
        quads.append(
            Quad(
                "transition",
                ((0.0, z_low), (r_low, z_low), (r_wall, z_high), (0.0, z_high)),
                (c.cells_radial, max(1, c.cells_transition)),
                (radial_ratio, 1.0),
                {"inner": "axis", "outer": "wall"},
                outer_arc=transition_arc_point(g),
            )
        )
    quads.append(
        Quad(
            "shaft",
            ((0.0, z_high), (r_wall, z_high), (r_wall, h_total), (0.0, h_total)),
            (c.cells_radial, c.cells_shaft),
            (radial_ratio, 1.0),
            {"inner": "axis", "outer": "wall", "top": "top"},
        )
    )
    return quads


def outlet_cells(geometry: SiloGeometry, counts: MeshCounts) -> int:
    """Cells across a flat bottom's outlet (the inner column): the share of the radius, at
    least 2 and at most all but one."""
    n_in = max(2, round(counts.cells_radial * geometry.outlet_radius / geometry.radius))
    return min(n_in, counts.cells_radial - 1)


def _flat_section(g: SiloGeometry, c: MeshCounts) -> list[Quad]:
    r_wall, r_out, h_total = g.radius, g.outlet_radius, g.height
    radial_ratio = 1.0 / c.wall_grading  # last (wall) cell over first (axis) cell
    h_low = flat_bottom_zone(g)
    n_in = outlet_cells(g, c)
    n_out = c.cells_radial - n_in
    quads = []
    for name, z0, z1, nz, gz, bottom, top in (
        ("lower", 0.0, h_low, c.cells_lower, c.outlet_grading, True, False),
        ("shaft", h_low, h_total, c.cells_shaft, 1.0, False, True),
    ):
        inner: dict[Side, str] = {"inner": "axis"}
        outer: dict[Side, str] = {"outer": "wall"}
        if bottom:
            inner["bottom"] = "outlet"
            outer["bottom"] = "wall"
        if top:
            inner["top"] = "top"
            outer["top"] = "top"
        quads.append(
            Quad(f"{name}-inner", ((0.0, z0), (r_out, z0), (r_out, z1), (0.0, z1)),
                 (n_in, nz), (1.0, gz), inner)
        )
        quads.append(
            Quad(f"{name}-outer", ((r_out, z0), (r_wall, z0), (r_wall, z1), (r_out, z1)),
                 (n_out, nz), (radial_ratio, gz), outer)
        )
    return quads


class _Placer:
    """Places r-z points of the half section in 3-D, front and back, as shared vertices."""

    def __init__(self, shape: Shape, counts: MeshCounts) -> None:
        self.shape = shape
        self.thickness = counts.thickness
        self.half = math.radians(counts.wedge_angle_deg) / 2
        self.vertices: list[Point3] = []
        self._index: dict[Point3, int] = {}

    def vertex(self, p: Point3) -> int:
        """The index of a vertex (rounded to 1 nm), added if new."""
        key = (round(p[0], _DIGITS) + 0.0, round(p[1], _DIGITS) + 0.0, round(p[2], _DIGITS) + 0.0)
        if key not in self._index:
            self._index[key] = len(self.vertices)
            self.vertices.append(key)
        return self._index[key]

    def place(self, p: Point2) -> tuple[Point3, Point3]:
        """The front and back point of an r-z point: the wedge's two sides, or the slab's."""
        r, z = p
        if self.shape == "axisymmetric":
            x, y = r * math.cos(self.half), r * math.sin(self.half)
            return (x, -y, z), (x, y, z)
        return (r, 0.0, z), (r, self.thickness, z)

    def pair(self, p: Point2) -> tuple[int, int]:
        """The front and back vertex of an r-z point."""
        front, back = self.place(p)
        return self.vertex(front), self.vertex(back)


def extrude(quads: list[Quad], shape: Shape, counts: MeshCounts) -> BlockMesh:
    """Turn the half section's quads into blocks: a wedge about z, or a one-cell slab.

    Vertices shared by neighbouring quads are shared by the blocks; a point on the axis
    of the wedge is one vertex for both sides (the collapsed axis).
    """
    at = _Placer(shape, counts)
    blocks: list[Hex] = []
    arcs: list[tuple[int, int, Point3]] = []
    patches: dict[str, list[tuple[int, int, int, int]]] = {name: [] for name in PATCHES}
    for q in quads:
        (f0, b0), (f1, b1), (f2, b2), (f3, b3) = (at.pair(p) for p in q.corners)
        if q.outer_arc is not None:
            mid_front, mid_back = at.place(q.outer_arc)
            arcs += [(f1, f2, mid_front), (b1, b2, mid_back)]
        # local x1 radial (inner -> outer), x2 out of plane (front -> back), x3 up
        hv = (f0, f1, b1, b0, f3, f2, b2, b3)
        blocks.append(
            Hex(q.name, hv, (q.cells[0], 1, q.cells[1]), (q.grading[0], 1.0, q.grading[1]))
        )
        sides: dict[str, str] = {"front": "front", "back": "back"}
        sides.update({str(k): v for k, v in q.patches.items()})
        for side, patch in sides.items():
            i0, i1, i2, i3 = _HEX_FACES[side]
            patches[patch].append((hv[i0], hv[i1], hv[i2], hv[i3]))
    return BlockMesh(shape, at.vertices, blocks, patches, arcs)
