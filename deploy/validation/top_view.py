"""The bed's final surface seen from above, fine enough to show a rim one grain high (issue 26:
the paper's Fig. 11 corona). Each grain is drawn as the cap of its sphere, y + sqrt(r² − d²)
over the cells within its radius, and a cell keeps the highest cap: the height a camera looking
down would see. Computed from a result's last frame when the member is archived, because the
archive keeps no grain frames (megabytes per run) and the report must be written from the
repository alone."""
import numpy as np

CELL_M = 0.5e-3  # a quarter of the smallest grain diameter of the k = 3 beds (2.4 mm)
GROUP = "observables/top_view"


def surface_raster(position, radius, cell=CELL_M):
    """(height[j][i] of the highest grain cap over cell (i along x, j along z), NaN where none,
    origin (x0, z0) of cell (0, 0)'s corner)."""
    x, y, z = position[:, 0], position[:, 1], position[:, 2]
    origin = np.array([(x - radius).min(), (z - radius).min()])
    shape = (int(np.ceil(((z + radius).max() - origin[1]) / cell)) + 1,
             int(np.ceil(((x + radius).max() - origin[0]) / cell)) + 1)
    height = np.full(shape[0] * shape[1], -np.inf)
    ci = np.floor((x - origin[0]) / cell).astype(int)
    cj = np.floor((z - origin[1]) / cell).astype(int)
    reach = int(np.ceil(radius.max() / cell)) + 1
    for dj in range(-reach, reach + 1):
        for di in range(-reach, reach + 1):
            i, j = ci + di, cj + dj
            dx = origin[0] + (i + 0.5) * cell - x
            dz = origin[1] + (j + 0.5) * cell - z
            inside = (dx * dx + dz * dz < radius * radius) & (i >= 0) & (j >= 0) & (i < shape[1]) & (j < shape[0])
            cap = y[inside] + np.sqrt(radius[inside] ** 2 - dx[inside] ** 2 - dz[inside] ** 2)
            np.maximum.at(height, j[inside] * shape[1] + i[inside], cap)
    height[np.isinf(height)] = np.nan
    return height.reshape(shape), origin


def write(src, dst):
    """Writes the top view of result file `src`'s last frame and the projectile's initial
    position into the open h5py file `dst`; nothing when `src` keeps no frames."""
    if "particles/bed/position/value" not in src:
        return
    position = src["particles/bed/position/value"][-1]
    radius = src["particles/bed/radius"]
    radius = radius[-1] if radius.ndim > 1 else radius[()]
    height, origin = surface_raster(position, radius)
    group = dst.require_group(GROUP)
    data = group.create_dataset("height", data=height.astype("float32"), compression="gzip", shuffle=True)
    data.attrs["unit"] = "m"
    group.attrs["cell_size"] = CELL_M
    group.attrs["origin"] = origin
    group.attrs["description"] = ("height of the highest grain cap over each x-z cell of the final frame, "
                                  "[j][i] is cell (i along x, j along z); NaN where no grain")


def read(path):
    """(height map, origin, cell size, projectile's initial x-z) of an archived result, or None."""
    import h5py
    with h5py.File(path, "r") as f:
        if GROUP not in f:
            return None
        group = f[GROUP]
        centre = f["observables/projectile/position/value"][0]
        return group["height"][()], group.attrs["origin"], float(group.attrs["cell_size"]), (centre[0], centre[2])
