"""Each subcommand's examples: its ``--help`` ends with them, one per line to copy.

``tests/test_cli.py`` parses every line and runs them in this order in an empty directory (the
demo's excepted: it has its own test), so each may use the files the ones above it wrote. A new
subcommand adds its examples here.
"""

from __future__ import annotations

EXAMPLES: dict[str, list[str]] = {
    "demo": [
        "schuler demo            # the whole story on the built-in flight; writes out/demo/",
        "schuler demo -q         # only the closing summary table",
    ],
    "attitude-errors": [
        "schuler attitude-errors",
        "schuler attitude-errors --alpha-deg 0.1 --omega-h 0.3 0.6 --plot coning.png",
    ],
    "simulate": [
        "schuler simulate examples/profiles/flight.toml -o out/flight --grade navigation --seed 1",
        "schuler simulate examples/profiles/static.toml -o out/static --grade tactical --rate 200",
        "schuler simulate examples/profiles/static.toml -o out/pulses --grade navigation --pulses",
        "schuler simulate --from-truth out/flight/truth.csv -o out/refit --grade tactical",
        "schuler simulate examples/profiles/land-drive.toml -o out/drive --grade tactical "
        "--gnss-rate 1 --gnss-sigma 1,2,0.1 --lever-arm 0.5,0,-1.2 --outages 300:60:180 "
        "--odometer-rate 10",
    ],
    "allan": [
        "schuler allan out/static/imu.csv --plot out/static/allan.png",
        "schuler allan out/static/imu.csv --json",
    ],
    "selftest": [
        "schuler selftest                       # the software's known answers only",
        "schuler selftest out/flight/imu.csv    # and every check of the file's data",
        "schuler selftest out/static/imu.csv --json",
    ],
    "align": [
        "schuler align out/static/imu.csv --lat 34.25 --lon 108.9 --h 380 --method fine --json",
        "schuler align out/static/imu.csv --lat 34.25 --lon 108.9 --h 380 --window 0:60",
    ],
    "navigate": [
        "schuler navigate out/flight/imu.csv --init out/flight/truth.csv -o out/flight/nav.csv",
        "schuler navigate out/flight/imu.csv --init out/flight/truth.csv -o out/flight/nav.parquet",
        "schuler navigate out/flight/imu.csv --init out/flight/truth.csv -o "
        "out/flight/nav-baro.csv --vertical damp3 --time-constant 60 --baro out/flight/baro.csv",
        "schuler navigate out/static/imu.csv --align-first 120 --align-method fine --lat 34.25 "
        "--lon 108.9 --h 380 --vertical hold -o out/static/nav.csv",
    ],
    "integrate": [
        "schuler integrate out/drive/imu.csv --gnss out/drive/gnss.csv --init "
        "out/drive/truth.csv --grade tactical --lever-arm 0.5,0,-1.2 --outages 300:60:180 "
        "--nhc --smooth --truth out/drive/truth.csv -o out/drive/nav.csv",
    ],
    "crosscheck": [
        "schuler crosscheck out/flight/imu.csv --init out/flight/truth.csv --plot out/cc.png",
    ],
    "report": [
        "schuler report out/flight/nav.csv --truth out/flight/truth.csv --imu out/flight/imu.csv "
        "--grade navigation -o out/flight/report.html",
        "schuler report out/flight/nav.parquet -o out/flight/report-parquet.html",
    ],
    "analyze": [
        "schuler analyze closed-form --lat 45 --plot out/closed-form.png",
        "schuler analyze covariance examples/profiles/level-hour.toml --grade navigation --json",
        "schuler analyze budget examples/profiles/level-hour.toml --grade tactical --plot "
        "out/budget.png",
        "schuler analyze montecarlo examples/profiles/level-hour.toml --grade tactical --runs 20 "
        "--compare --json --at 1800",
        "schuler analyze covariance --trajectory out/flight/truth.csv --grade navigation "
        "--free-vertical --at 600 --json",
        "schuler analyze computational examples/profiles/flight.toml --rates 100,200 "
        "--algorithms optimal-2,previous-1",
    ],
    "simulate-table": [
        "schuler simulate-table examples/calibration/multi-position.toml -o out/table --grade "
        "tactical --seed 1",
    ],
    "calibrate": [
        "schuler calibrate out/table/imu.csv --plan examples/calibration/multi-position.toml "
        "-o out/cal.toml",
        "schuler navigate out/table/imu.csv --init out/table/truth.csv --config out/cal.toml "
        "-o out/table/nav.csv",
    ],
}
"""Command name -> its examples, in the order ``tests/test_cli.py`` runs them."""
