"""Charts: GeoJSON lakes and seas loaded into the local plane (x yards east, y yards north).

A chart is a GeoJSON FeatureCollection whose top-level ``properties`` give ``name`` and
``origin`` {lat, lon, alt_m}.  Each feature has ``properties.kind``: ``shore`` (Polygon, the outer
water boundary; holes are islands), ``island`` (Polygon), ``zone`` (Polygon, with ``name`` and
optional ``center_xy_yd`` / ``water``) or ``beacon`` (Point, with ``name``).  Coordinates are
lon/lat (RFC 7946); an optional ``properties.xy_yd`` holds the same geometry in local yards and,
when present, is used after checking it agrees with lon/lat.  See docs/chart.md.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..geo import Frame
from ..sensing import geometry as _geometry

XY_TOLERANCE_YD = 5.0  # allowed disagreement between xy_yd and lon/lat
KINDS = ("shore", "island", "zone", "beacon")


def lonlat_to_local(lon, lat, origin):
    """WGS-84 lon/lat (deg) to local yards (x east, y north) about origin (lat, lon[, alt_m]): the
    same ENU frame the DIS layer uses (oodsim.geo), so chart and network positions agree."""
    x, y, _ = _frame(origin).from_geodetic(np.asarray(lat, float), np.asarray(lon, float),
                                             origin[2] if len(origin) > 2 else 0.0)
    return x, y


def local_to_lonlat(x, y, origin):
    """Inverse of :func:`lonlat_to_local`: yards east/north about origin to (lon, lat) degrees, on the
    surface at the origin's altitude (a few fixed-point steps on the horizontal position)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    frame, alt = _frame(origin), (origin[2] if len(origin) > 2 else 0.0)
    tx, ty = x, y
    for _ in range(4):
        lat, lon, _ = frame.to_geodetic(tx, ty, 0.0)
        bx, by, _ = frame.from_geodetic(lat, lon, alt)
        tx, ty = tx + (x - bx), ty + (y - by)
    return lon, lat


def _frame(origin) -> Frame:
    return Frame(origin[0], origin[1], origin[2] if len(origin) > 2 else 0.0)


def points_in_polygon(x, y, poly):
    """Even-odd crossing test, vectorised over points (x, y) for one polygon (K, 2) -> bool."""
    grid = _geometry.EdgeGrid(ring_segments(np.asarray(poly, float)), dense=True)
    return _first_odd_group(x, y, grid, inside=0)


def ring_segments(ring):
    """Closed ring (K, 2) -> its K edges as rows x1, y1, x2, y2."""
    return np.hstack([ring, np.roll(ring, -1, axis=0)])


@dataclass
class Chart:
    """A chart in local yards; polygons are open rings (K, 2), no repeated closing vertex."""

    name: str
    origin: tuple  # (lat deg, lon deg, alt_m)
    shore: np.ndarray
    islands: list
    zones: dict
    zone_centers: dict
    beacons: dict
    zone_water: dict = field(default_factory=dict)  # zone name -> "open" | "restricted"
    source: str = ""

    @cached_property
    def rings(self):
        """All land-water boundaries: the shore first, then each island."""
        return [self.shore, *self.islands]

    @cached_property
    def segments(self):
        """(M, 4) array of every land-water edge x1, y1, x2, y2."""
        return np.vstack([ring_segments(r) for r in self.rings])

    @cached_property
    def vertices(self):
        """(V, 2) every boundary vertex; vertex k starts segment k."""
        return np.vstack(self.rings)

    @cached_property
    def vertex_segments(self):
        """(V, 2) indices of the two segments meeting at each vertex (previous, next)."""
        out, start = [], 0
        for r in self.rings:
            k = np.arange(len(r)) + start
            out.append(np.stack([np.roll(k, 1), k], axis=1))
            start += len(r)
        return np.vstack(out)

    @cached_property
    def bounds(self):
        """(xmin, ymin, xmax, ymax) of the shore, yards."""
        return (*self.shore.min(axis=0).tolist(), *self.shore.max(axis=0).tolist())

    def edge_grid(self, dense=None):
        """The EdgeGrid of the land-water boundary (group 0), built once; dense=True: a one-cell grid
        (every edge tested).  Default: geometry.DENSE_CHART."""
        dense = _geometry.DENSE_CHART if dense is None else bool(dense)
        key = "_edge_grid_dense" if dense else "_edge_grid"
        grid = self.__dict__.get(key)
        if grid is None:
            grid = self.__dict__[key] = _geometry.EdgeGrid(self.segments, dense=dense)
        return grid

    @cached_property
    def zone_names(self):
        """Zone names in file order."""
        return list(self.zones)

    def zone_grid(self, dense=None):
        """EdgeGrid of all zone polygons, each edge labelled with its zone's index; built once."""
        dense = _geometry.DENSE_CHART if dense is None else bool(dense)
        key = "_zone_grid_dense" if dense else "_zone_grid"
        grid = self.__dict__.get(key)
        if grid is None:
            rings = [ring_segments(np.asarray(p, float)) for p in self.zones.values()]
            edges = np.vstack(rings) if rings else np.empty((0, 4))
            group = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
            grid = self.__dict__[key] = _geometry.EdgeGrid(edges, group, dense=dense)
        return grid

    @cached_property
    def zone_arrays(self):
        """Zone and beacon data as arrays: names (Z + 1, object, '' last), centres (Z + 1, 2, nan
        last), restricted (Z + 1, bool, False last), beacon names and beacon positions (B, 2); index -1
        (outside every zone) reads the last row."""
        names = self.zone_names
        return dict(
            names=np.array([*names, ""], dtype=object),
            centers=np.array([self.zone_centers[z] for z in names] + [(np.nan, np.nan)], dtype=float).reshape(-1, 2),
            restricted=np.array([self.zone_water.get(z) == "restricted" for z in names] + [False]),
            beacon_names=list(self.beacons),
            beacons=np.array(list(self.beacons.values()), dtype=float).reshape(-1, 2),
        )

    def is_water(self, x, y):
        """True where (x, y) is inside the shore and outside every island (vectorised).

        Islands lie inside the shore and apart, so the even-odd count over all rings at once is the answer.
        """
        return _first_odd_group(x, y, self.edge_grid(), inside=0)

    def zone_index(self, x, y):
        """Index into zone_names of the first zone containing each point, -1 outside all."""
        return _first_odd_group(x, y, self.zone_grid())

    def zone_of(self, x, y):
        """Zone name of each point ('' outside every zone)."""
        return self.zone_arrays["names"][self.zone_index(x, y)]


def _first_odd_group(x, y, grid, inside=None):
    """geometry.first_odd_group over points of any (broadcast) shape: the first edge group whose
    rings contain each point by the even-odd rule, -1 for none; with inside=g, whether that is g."""
    if type(x) is np.ndarray and type(y) is np.ndarray and x.ndim == 1 and x.shape == y.shape \
            and x.dtype == y.dtype == np.float64:
        fx, fy = x.flags, y.flags
        if fx.c_contiguous and fy.c_contiguous and fx.writeable and fy.writeable:
            out = _geometry.first_odd_groups(x, y, grid.params, grid.index, grid.edges, grid.group, grid.n_groups)
            return out if inside is None else out == inside
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    out = _geometry.first_odd_groups(np.array(x, order="C").ravel(), np.array(y, order="C").ravel(), grid.params,
                                     grid.index, grid.edges, grid.group, grid.n_groups)
    return (out if inside is None else out == inside).reshape(x.shape)


# ---------------------------------------------------------------- loading


def builtin_charts():
    """Names of the charts shipped with oodsim."""
    d = resources.files("oodsim.world") / "charts"
    return sorted(p.name[: -len(".geojson")] for p in d.iterdir() if p.name.endswith(".geojson"))


def _resolve(name_or_path):
    """Built-in chart name -> packaged file; anything else is a path."""
    s = str(name_or_path)
    if isinstance(name_or_path, Path) or "/" in s or "\\" in s or s.endswith((".json", ".geojson")):
        return Path(s)
    if s in builtin_charts():
        return Path(str(resources.files("oodsim.world") / "charts" / f"{s}.geojson"))
    raise UserError(f"chart {s!r}: not a built-in chart (expected one of {', '.join(builtin_charts())} "
                    "or a path to a .geojson file)")


def load_chart(name_or_path) -> Chart:
    """Load a built-in chart by name (e.g. 'roys_lake') or a GeoJSON file by path."""
    path = _resolve(name_or_path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"{path}: cannot read chart ({exc.__class__.__name__}: {exc})") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: line {exc.lineno}: invalid JSON ({exc.msg})") from None
    return _parse(doc, str(path))


def _parse(doc, src):
    """Validate a GeoJSON document and build the Chart; every failure is one UserError line."""
    if not isinstance(doc, dict) or doc.get("type") != "FeatureCollection":
        raise UserError(f"{src}: expected a GeoJSON FeatureCollection at top level")
    props = doc.get("properties") or {}
    origin = props.get("origin")
    if not isinstance(origin, dict) or not all(isinstance(origin.get(k), (int, float)) for k in ("lat", "lon")):
        raise UserError(f"{src}: properties.origin: expected {{\"lat\": deg, \"lon\": deg, \"alt_m\": m}}")
    if not (-90 < origin["lat"] < 90 and -180 <= origin["lon"] <= 180):
        raise UserError(f"{src}: properties.origin: lat/lon out of range")
    org = (float(origin["lat"]), float(origin["lon"]), float(origin.get("alt_m", 0.0)))
    feats = doc.get("features")
    if not isinstance(feats, list):
        raise UserError(f"{src}: features: expected a list of GeoJSON features")
    shore, islands, zones, centers, water, beacons = None, [], {}, {}, {}, {}
    for i, f in enumerate(feats):
        fp = (f or {}).get("properties") or {}
        kind, fname = fp.get("kind"), fp.get("name")
        where = f"{src}: feature {i}" + (f" ({kind} {fname!r})" if fname else f" ({kind})" if kind else "")
        if kind not in KINDS:
            raise UserError(f"{where}: properties.kind = {kind!r}, expected one of {', '.join(KINDS)}")
        geom = f.get("geometry") or {}
        gtype = "Point" if kind == "beacon" else "Polygon"
        if geom.get("type") != gtype:
            raise UserError(f"{where}: geometry.type = {geom.get('type')!r}, expected {gtype}")
        if kind in ("zone", "beacon") and not isinstance(fname, str):
            raise UserError(f"{where}: properties.name: expected a string")
        if kind == "beacon":
            beacons[fname] = tuple(_point(geom.get("coordinates"), fp.get("xy_yd"), org, where))
            continue
        rings = _polygon(geom.get("coordinates"), fp.get("xy_yd"), org, where)
        if kind == "shore":
            if shore is not None:
                raise UserError(f"{where}: a second shore feature, expected exactly one")
            shore, holes = rings[0], rings[1:]
            islands.extend(holes)
        elif kind == "island":
            islands.extend(rings[:1])
        else:
            zones[fname] = rings[0]
            c = fp.get("center_xy_yd")
            if c is None:
                c = rings[0].mean(axis=0)
            elif not (isinstance(c, list) and len(c) == 2 and all(isinstance(v, (int, float)) for v in c)):
                raise UserError(f"{where}: properties.center_xy_yd: expected [x, y] in yards")
            centers[fname] = (float(c[0]), float(c[1]))
            water[fname] = str(fp.get("water", "open"))
    if shore is None:
        raise UserError(f"{src}: no feature with properties.kind = 'shore' (expected exactly one)")
    return Chart(name=str(props.get("name") or Path(src).stem), origin=org, shore=shore, islands=islands,
                 zones=zones, zone_centers=centers, beacons=beacons, zone_water=water, source=src)


def _ring(coords, where, label):
    """One ring of [lon, lat] or [x, y] pairs -> (K, 2) open ring, K >= 3."""
    try:
        a = np.asarray(coords, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None or a.ndim != 2 or a.shape[1] < 2 or not np.isfinite(a).all():
        raise UserError(f"{where}: {label}: expected a list of [x, y] number pairs")
    a = a[:, :2]
    if len(a) > 1 and np.array_equal(a[0], a[-1]):
        a = a[:-1]
    if len(np.unique(a, axis=0)) < 3:
        raise UserError(f"{where}: {label}: polygon has {len(a)} distinct points, expected at least 3")
    return a


def _polygon(coords, xy, org, where):
    """Polygon coordinates (and optional xy_yd) -> list of rings in local yards."""
    if not isinstance(coords, list) or not coords:
        raise UserError(f"{where}: geometry.coordinates: expected a list of rings")
    out = []
    for k, c in enumerate(coords):
        ll = _ring(c, where, f"geometry.coordinates[{k}]")
        gx, gy = lonlat_to_local(ll[:, 0], ll[:, 1], org)
        ring = np.column_stack([gx, gy])
        if xy is not None:
            if not isinstance(xy, list) or len(xy) != len(coords):
                raise UserError(f"{where}: properties.xy_yd: expected {len(coords)} ring(s) like geometry")
            local = _ring(xy[k], where, f"properties.xy_yd[{k}]")
            _agree(local, ring, where, f"properties.xy_yd[{k}]")
            ring = local
        out.append(ring)
    return out


def _point(coords, xy, org, where):
    """Point coordinates (and optional xy_yd) -> (x, y) yards."""
    if not (isinstance(coords, list) and len(coords) >= 2 and all(isinstance(v, (int, float)) for v in coords[:2])):
        raise UserError(f"{where}: geometry.coordinates: expected [lon, lat]")
    gx, gy = lonlat_to_local(coords[0], coords[1], org)
    p = np.array([float(gx), float(gy)])
    if xy is not None:
        if not (isinstance(xy, list) and len(xy) == 2 and all(isinstance(v, (int, float)) for v in xy)):
            raise UserError(f"{where}: properties.xy_yd: expected [x, y] in yards")
        local = np.asarray(xy, float)
        _agree(local[None, :], p[None, :], where, "properties.xy_yd")
        p = local
    return float(p[0]), float(p[1])


def _agree(local, geo, where, label):
    """xy_yd and lon/lat must describe the same place (within XY_TOLERANCE_YD)."""
    if local.shape != geo.shape:
        raise UserError(f"{where}: {label}: {len(local)} points but geometry has {len(geo)}")
    err = float(np.hypot(*(local - geo).T).max())
    if err > XY_TOLERANCE_YD:
        raise UserError(f"{where}: {label}: differs from geometry lon/lat by {err:.0f} yd "
                        f"(expected within {XY_TOLERANCE_YD:.0f} yd; edit both or drop xy_yd)")
