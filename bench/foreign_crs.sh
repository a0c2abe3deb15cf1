#!/usr/bin/env bash
# One drive run three times: on its native map and DEM, and on both reprojected by gdalwarp into
# UTM 32N (EPSG:25832) and into Web Mercator (EPSG:3857), pidloc's metadata dropped, as a user's
# orthophoto would come. Prints each run's fused error and the RMSE between the fused
# trajectories of the foreign-CRS runs and the native one, horizontal and in height (the drive's
# start is the simulator's map origin, so the frames share their horizontal axes).
# Usage: bench/foreign_crs.sh DRIVE OUT [PIDLOC]   (DRIVE: <root>/raw_data/<date>/<drive>)
set -euo pipefail
drive=$(cd "$1" && pwd)
out=$2
pidloc=${3:-build/bin/pidloc}
root=$(dirname "$(dirname "$(dirname "$drive")")")
name=$(basename "$drive")
map="$root/satellite/$name.tif"
dem="$root/satellite/${name}_dem.tif"
mkdir -p "$out"
gdalwarp -q -overwrite -nomd -t_srs EPSG:25832 -tr 0.2 0.2 -r bilinear "$map" "$out/map_25832.tif"
gdalwarp -q -overwrite -nomd -t_srs EPSG:3857 -tr 0.3 0.3 -r bilinear "$map" "$out/map_3857.tif"
gdalwarp -q -overwrite -nomd -t_srs EPSG:25832 -tr 1 1 -r bilinear -ot Float32 "$dem" "$out/dem_25832.tif"
gdalwarp -q -overwrite -nomd -t_srs EPSG:3857 -tr 1.5 1.5 -r bilinear -ot Float32 "$dem" "$out/dem_3857.tif"
run() {  # name, map, dem
  rm -rf "$out/$1"
  "$pidloc" run --sequence "$drive" --out "$out/$1" --config configs/run.yaml --map "$2" --dem "$3" --quiet \
    > "$out/$1.log" 2>&1
}
run native "$map" "$dem"
run utm "$out/map_25832.tif" "$out/dem_25832.tif"
run mercator "$out/map_3857.tif" "$out/dem_3857.tif"
/usr/bin/python3 - "$out" <<'PY'
import json, sys, numpy as np
out = sys.argv[1]
def xyz(run):
    return np.loadtxt(f"{out}/{run}/fused.txt")[:, [3, 7, 11]]
native = xyz("native")
for run in ("native", "utm", "mercator"):
    m = json.load(open(f"{out}/{run}/metrics.json"))
    d = xyz(run) - native
    horizontal = np.sqrt(np.mean(np.sum(d[:, :2] ** 2, axis=1)))
    # The frames' origins share latitude and longitude; their heights differ by a constant.
    height = np.sqrt(np.mean((d[:, 2] - np.mean(d[:, 2])) ** 2))
    print(f"{run:9s} fused horizontal RMSE vs truth {m['fused']['ape_horizontal_m']['rmse']:.3f} m; "
          f"vs the native run: horizontal {horizontal:.4f} m, height {height:.4f} m")
    print(f"          map: {m['map_frame']['map']}")
    print(f"          DEM: {m['map_frame']['dem']}; {m['map_frame']['dem_heights']}")
PY
