#!/usr/bin/env bash
# Set up uavnav_mj on a fresh Debian/Ubuntu machine: system packages, a virtual environment in
# .venv, the CPU build of torch first (a plain install would pull a multi-GB CUDA build), then the
# package itself (editable) with every extra (train, video, ray), its test tools (dev) and the
# documentation tools (docs).
set -euo pipefail
cd "$(dirname "$0")/.."

if command -v apt-get >/dev/null 2>&1; then
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  # libosmesa6: headless software rendering (MUJOCO_GL=osmesa); libegl1: the EGL fallback;
  # chromium: headless screenshots of the documentation site (scripts/docs_screenshots.py)
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends libosmesa6 libegl1 libgl1 chromium
fi

PY=${PYTHON:-python3}
[ -d .venv ] || "$PY" -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip "setuptools>=69" wheel
# torch first, CPU build: 2.13.0 lies on the project machines' disk; elsewhere take PyTorch's CPU index
pip install -q torch==2.13.0 || pip install -q torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu
pip install -q -e ".[all,dev,docs]"
python -c "import torch, mujoco, dm_control, gymnasium, stable_baselines3, proxsuite; print('torch', torch.__version__, '| mujoco', mujoco.__version__)"
