# SPDX-License-Identifier: GPL-3.0-or-later
"""A one-node Slurm cluster on 127.0.0.1 for tests and benchmarks: munged, slurmctld and
slurmd from Debian's packages (munge, slurm-wlm), with a generated slurm.conf, munge key,
state and logs in a folder of its own, free ports, and no cgroups (proctrack/linuxproc,
task/none), so it runs in a container. Needs root (slurmd starts every job's steps as the
job's user). Nothing outside the folder is touched; stop() ends exactly the daemons that
start() started, by their pids.

    with LoopbackCluster(folder) as cluster:
        subprocess.run(["sbatch", ...], env=cluster.env)
        cluster.wait_until_idle(timeout=300)
"""

import os
import shutil
import signal
import socket
import subprocess
import time

DAEMONS = ("munged", "slurmctld", "slurmd")


def missing_programs():
    """The programs the cluster needs that are not installed (scripts/install_deps.sh
    installs them)."""
    return [p for p in DAEMONS + ("munge", "sbatch", "squeue", "scontrol", "scancel")
            if shutil.which(p) is None and not os.path.exists("/usr/sbin/" + p)]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _program(name):
    return shutil.which(name) or "/usr/sbin/" + name


class LoopbackCluster:
    def __init__(self, folder, cpus=2, memory_mb=4000):
        # The munge socket's path must fit a UNIX socket address (108 bytes).
        self.folder = os.path.abspath(folder)
        self.cpus, self.memory_mb = cpus, memory_mb
        self.node = socket.gethostname().split(".")[0]
        self.pids = {}
        self.conf = os.path.join(self.folder, "slurm.conf")
        self.env = dict(os.environ, SLURM_CONF=self.conf)

    def _path(self, *parts):
        return os.path.join(self.folder, *parts)

    def _write_config(self):
        for sub in ("munge", "state", "spool"):
            os.makedirs(self._path(sub), exist_ok=True)
        os.chmod(self._path("munge"), 0o700)
        with open(self._path("munge", "munge.key"), "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(self._path("munge", "munge.key"), 0o400)
        user = "root"
        lines = {
            "ClusterName": "sspcloopback",
            "SlurmctldHost": "%s(127.0.0.1)" % self.node,
            "SlurmctldPort": _free_port(),
            "SlurmdPort": _free_port(),
            "AuthType": "auth/munge",
            "AuthInfo": "socket=" + self._path("munge", "munge.socket"),
            "CredType": "cred/munge",
            "SlurmUser": user,
            "SlurmdUser": user,
            "StateSaveLocation": self._path("state"),
            "SlurmdSpoolDir": self._path("spool"),
            "SlurmctldPidFile": self._path("slurmctld.pid"),
            "SlurmdPidFile": self._path("slurmd.pid"),
            "SlurmctldLogFile": self._path("slurmctld.log"),
            "SlurmdLogFile": self._path("slurmd.log"),
            # No cgroups: processes are tracked by their parent pids, tasks are not bound.
            "ProctrackType": "proctrack/linuxproc",
            "TaskPlugin": "task/none",
            "JobAcctGatherType": "jobacct_gather/none",
            "AccountingStorageType": "accounting_storage/none",
            "SchedulerType": "sched/backfill",
            "SelectType": "select/cons_tres",
            "SelectTypeParameters": "CR_Core_Memory",
            # A task without --mem gets this much (else all of the node's, one at a time).
            "DefMemPerCPU": 1000,
            "MpiDefault": "none",
            "ReturnToService": 2,
            "KillWait": 2,
            # Finished jobs stay queryable (scontrol show job) for the tests' checks.
            "MinJobAge": 600,
        }
        text = "".join("%s=%s\n" % kv for kv in lines.items())
        text += ("NodeName=%s NodeAddr=127.0.0.1 CPUs=%d RealMemory=%d State=UNKNOWN\n"
                 % (self.node, self.cpus, self.memory_mb))
        text += "PartitionName=debug Nodes=%s Default=YES MaxTime=INFINITE State=UP\n" % self.node
        with open(self.conf, "w") as f:
            f.write(text)

    def _read_pid(self, name, timeout=10.0):
        path = self._path("munge", "munged.pid") if name == "munged" else \
            self._path(name + ".pid")
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                with open(path) as f:
                    return int(f.read().strip())
            except (OSError, ValueError):
                time.sleep(0.1)
        raise RuntimeError("%s did not start: no %s (log: %s)" % (name, path, self._log(name)))

    def _log(self, name):
        path = self._path("munge", "munged.log") if name == "munged" else \
            self._path(name + ".log")
        try:
            with open(path) as f:
                return f.read()[-2000:]
        except OSError:
            return "none"

    def start(self, timeout=60.0):
        if os.geteuid() != 0:
            raise RuntimeError("the loopback Slurm cluster needs root (slurmd starts jobs "
                               "as their users)")
        missing = missing_programs()
        if missing:
            raise RuntimeError("not installed: %s (scripts/install_deps.sh installs munge "
                               "and slurm-wlm)" % ", ".join(missing))
        os.makedirs(self.folder, exist_ok=True)
        self._write_config()
        m = self._path("munge")
        subprocess.run([_program("munged"), "--force", "--socket", os.path.join(m, "munge.socket"),
                        "--key-file", os.path.join(m, "munge.key"),
                        "--log-file", os.path.join(m, "munged.log"),
                        "--pid-file", os.path.join(m, "munged.pid"),
                        "--seed-file", os.path.join(m, "munged.seed")], check=True)
        self.pids["munged"] = self._read_pid("munged")
        for daemon in ("slurmctld", "slurmd"):
            # slurmctld -c: a clean start, no state of an earlier cluster.
            extra = ["-c"] if daemon == "slurmctld" else []
            subprocess.run([_program(daemon), "-f", self.conf] + extra, check=True,
                           env=self.env)
            self.pids[daemon] = self._read_pid(daemon)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            p = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True,
                               env=self.env)
            if p.returncode == 0 and p.stdout.strip() == "idle":
                return self
            time.sleep(0.5)
        raise RuntimeError("the node did not come up within %.0f s (slurmctld log: %s; "
                           "slurmd log: %s)" % (timeout, self._log("slurmctld"),
                                                self._log("slurmd")))

    def stop(self):
        """Cancels every job, then ends the daemons start() started (TERM, then KILL)."""
        if "slurmctld" in self.pids:
            subprocess.run(["scancel", "--full", "-u", "root"], env=self.env,
                           capture_output=True)
        for name in reversed(DAEMONS):
            pid = self.pids.pop(name, None)
            if pid is None:
                continue
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                continue
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline:
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    break
                time.sleep(0.1)
            else:
                os.kill(pid, signal.SIGKILL)

    def __enter__(self):
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc):
        self.stop()

    # -- queries

    def run(self, *cmd, check=True):
        p = subprocess.run(list(cmd), capture_output=True, text=True, env=self.env)
        if check and p.returncode != 0:
            raise RuntimeError("%s failed: %s" % (" ".join(cmd), p.stderr.strip()))
        return p.stdout

    def tasks(self, job):
        """{array task index: state} of array job `job` ("COMPLETED", "CANCELLED", ...)."""
        states = {}
        for line in self.run("scontrol", "-o", "show", "job", str(job)).splitlines():
            fields = dict(f.split("=", 1) for f in line.split() if "=" in f)
            if fields.get("ArrayJobId") == str(job) and "ArrayTaskId" in fields:
                states[fields["ArrayTaskId"]] = fields["JobState"]
        return states

    def wait_until_idle(self, timeout):
        """Waits until no job is pending or running; raises after `timeout` seconds."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not self.run("squeue", "-h", "-o", "%i").strip():
                return
            time.sleep(0.5)
        raise RuntimeError("jobs still queued after %.0f s:\n%s"
                           % (timeout, self.run("squeue", check=False)))
