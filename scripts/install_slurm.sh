#!/usr/bin/env bash
# Install a single-node Slurm (slurmctld, slurmd, the client commands) and munge from
# Debian's packages, for the slow tier's real-Slurm test (tests/slow/test_slurm_cluster.py)
# and for trying the slurm backend on one machine (docs/slurm.md).
#
# Installs only: it starts nothing and writes no configuration. The test writes its own
# slurm.conf and munge key in a temporary folder and starts each daemon as its own process.
#
#   bash scripts/install_slurm.sh          # as root, or with sudo available
set -euo pipefail

need=()
for cmd in slurmctld slurmd sbatch squeue scancel munged; do
    command -v "$cmd" >/dev/null 2>&1 || [ -x "/usr/sbin/$cmd" ] || need+=("$cmd")
done
if [ ${#need[@]} -eq 0 ]; then
    echo "slurm and munge are already installed"
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "install_slurm.sh: needs apt-get (Debian or Ubuntu); install slurm-wlm and munge by hand" >&2
    exit 2
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
        echo "install_slurm.sh: needs root (or sudo) to install packages" >&2
        exit 2
    fi
fi
export DEBIAN_FRONTEND=noninteractive
# policy-rc.d 101: the packages' postinst scripts must not start the daemons
if [ ! -e /usr/sbin/policy-rc.d ]; then
    $SUDO sh -c 'printf "#!/bin/sh\nexit 101\n" > /usr/sbin/policy-rc.d && chmod +x /usr/sbin/policy-rc.d'
    trap '$SUDO rm -f /usr/sbin/policy-rc.d' EXIT
fi
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
echo "installed: $(slurmctld -V 2>/dev/null || echo slurmctld), $(munged -V 2>/dev/null | head -1)"
