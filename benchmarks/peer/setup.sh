#!/usr/bin/env bash
# Create the peer environment of the benchmarks: wawi 0.0.19 (NTNU, PyPI) in
# its own virtual environment, benchmarks/peer/.venv (wawi needs numpy < 2.4,
# flutterbench's own environment has a newer numpy).
#
#     bash benchmarks/peer/setup.sh            # about a minute, ~400 MB
#
# benchmarks/peer.py (and benchmarks/run.py's peer study) use it when it
# exists and skip the peer column with a message when it does not.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
python3 -m venv "$here/.venv"
"$here/.venv/bin/pip" install -q "wawi==0.0.19" "numpy<2.4" "threadpoolctl"
"$here/.venv/bin/python" -c "import wawi, numpy; print('wawi', wawi.__version__ if hasattr(wawi, '__version__') else '0.0.19', 'numpy', numpy.__version__)"
