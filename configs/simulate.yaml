# pidloc simulate: the synthetic world and its sensors. Every key is optional; the value shown
# is the default. Command-line options (--frames, --seed, --trajectory, --start, --*-drives)
# take precedence over this file.

date: 2026_01_01            # KITTI raw date folder of the written drives
initial_heading_deg: 0.0    # heading of drive 1's first frame, counter-clockwise from East
same_area_drives: 1         # drives in the training area (frames go to train / test1)
cross_area_drives: 0        # drives each in an unseen area of its own (frames go to test2)
test_fraction: 0.2          # same-area frames held out for test1, in blocks of min(50, frames/10)

origin:                     # geodetic origin of the map frame (East-North-Up)
  lat: 49.015               # degrees; KITTI's Karlsruhe
  lon: 8.4343               # degrees
  alt: 116.4                # metres above the WGS84 ellipsoid

camera:                     # KITTI camera 2, rectified; intrinsics from KITTI's calibration
  width: 1242               # pixels
  height: 375               # pixels
  noise_sigma: 1.5          # pixel noise, 8-bit units
  shadows: true             # cast sun shadows (one shadow ray per pixel)

lidar:                      # Velodyne HDL-64E-like
  beams: 64                 # lasers
  azimuth_steps: 2083       # firings per revolution (0.173 degrees at 10 Hz)
  elevation_max_deg: 2.0    # uppermost beam
  elevation_min_deg: -24.8  # lowest beam
  max_range: 120.0          # metres
  range_noise: 0.02         # metres, 1 sigma
  dropout: 0.06             # fraction of returns lost at random

satellite:                  # the orthophoto and its per-frame tiles
  metres_per_pixel: 0.19583 # the cross-view KITTI tiles' 0.2 m/px (zoom 18 at latitude 49.015)
  tile_size: 512            # pixels, per-frame tiles in satmap/
  start_reach_m: 30.0       # metres: tiles centred this far from the truth still fit in the GeoTIFF (around-start protocol, +-20 m)
  dem_metres_per_pixel: 1.0 # the terrain model satellite/<drive>_dem.tif (altitudes, GeoTIFF)
  dem_error_m: 0.1          # metres, 1 sigma of its smooth error (a LiDAR DTM's is 0.1-0.2)

ground:                     # the ground texture raster
  resolution: 0.1           # metres per pixel of the ground texture (markings, sidewalks, fields)
  margin: 60.0              # metres of world beyond the drive on every side
