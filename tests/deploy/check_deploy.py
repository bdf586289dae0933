#!/usr/bin/python3
"""Static checks of deploy/: every manifest parses and references what exists.

  check_deploy.py --repo ROOT --smoke_server BINARY [unittest arguments]

- every YAML document under deploy/ parses (python3-yaml), names apiVersion, kind and a name,
  and lives in the smoke namespace; yamllint (strict, tests/deploy/yamllint.yaml) finds nothing
  (skipped with a message when yamllint is not installed);
- every ConfigMap, Secret and Service selector that a workload uses exists, and every named
  targetPort is a container port of the pods it selects;
- every --flag the manifests, the systemd unit and env file, and the Dockerfile pass to
  smoke-server appears in `smoke-server --help`, and every smoke-health flag in its --help;
- every file the Dockerfile COPYs or installs from the build context exists in the repository,
  and the EXPOSEd ports are the ones the flags listen on;
- `systemd-analyze verify` accepts the unit (its ExecStart pointed at the built binary;
  skipped with a message when systemd-analyze is not installed).
"""

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import yaml

ARGS = None
FLAG = re.compile(r"(?<![\w-])--([a-z][a-z0-9_]*)")


def repo_path(*parts):
    return os.path.join(ARGS.repo, *parts)


def yaml_files():
    return sorted(glob.glob(repo_path("deploy", "**", "*.yaml"), recursive=True))


def documents():
    """(file, document) for every non-empty YAML document under deploy/."""
    out = []
    for path in yaml_files():
        with open(path, encoding="utf-8") as f:
            for doc in yaml.safe_load_all(f):
                if doc is not None:
                    out.append((os.path.relpath(path, ARGS.repo), doc))
    return out


def pod_specs():
    """(file, workload name, pod template) of every Deployment and Fleet."""
    out = []
    for path, doc in documents():
        if doc["kind"] == "Deployment":
            out.append((path, doc["metadata"]["name"], doc["spec"]["template"]))
        elif doc["kind"] == "Fleet":
            out.append((path, doc["metadata"]["name"], doc["spec"]["template"]["spec"]["template"]))
    return out


def help_text(command):
    result = subprocess.run(command, capture_output=True, text=True, timeout=60, check=False)
    return result.stdout + result.stderr


class ManifestTest(unittest.TestCase):
    def test_every_document_parses_and_names_itself(self):
        docs = documents()
        self.assertGreaterEqual(len(yaml_files()), 8, "deploy/ lost manifests")
        for path, doc in docs:
            with self.subTest(file=path, kind=doc.get("kind")):
                self.assertIsInstance(doc, dict)
                self.assertIn("apiVersion", doc)
                self.assertIn("kind", doc)
                metadata = doc.get("metadata", {})
                self.assertTrue(metadata.get("name") or metadata.get("generateName"))
                if doc["kind"] != "Namespace":
                    self.assertEqual(metadata.get("namespace"), "smoke")
        kinds = sorted({doc["kind"] for _, doc in docs})
        for kind in ("Namespace", "Deployment", "Service", "ConfigMap", "Secret",
                     "PodDisruptionBudget", "Fleet", "FleetAutoscaler", "GameServerAllocation"):
            self.assertIn(kind, kinds)

    def test_yamllint_is_clean(self):
        yamllint = shutil.which("yamllint")
        if yamllint is None:
            self.skipTest("yamllint is not installed (apt-get install yamllint)")
        result = subprocess.run(
            [yamllint, "--strict", "-c", repo_path("tests", "deploy", "yamllint.yaml")]
            + yaml_files(),
            capture_output=True, text=True, check=False)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)

    def test_workloads_reference_objects_that_exist(self):
        defined = {(doc["kind"], doc["metadata"].get("name")) for _, doc in documents()}
        for path, name, template in pod_specs():
            for volume in template["spec"].get("volumes", []):
                with self.subTest(file=path, workload=name, volume=volume["name"]):
                    if "configMap" in volume:
                        self.assertIn(("ConfigMap", volume["configMap"]["name"]), defined)
                    if "secret" in volume:
                        self.assertIn(("Secret", volume["secret"]["secretName"]), defined)
            mounted = {v["name"] for v in template["spec"].get("volumes", [])}
            for container in template["spec"]["containers"]:
                for mount in container.get("volumeMounts", []):
                    self.assertIn(mount["name"], mounted, f"{path}: {container['name']}")

    def test_services_and_budgets_select_pods(self):
        pods = [(t["metadata"]["labels"], t["spec"]["containers"]) for _, _, t in pod_specs()]

        def selected(selector):
            return [c for labels, c in pods
                    if all(labels.get(k) == v for k, v in selector.items())]

        for path, doc in documents():
            if doc["kind"] == "Service":
                with self.subTest(file=path, service=doc["metadata"]["name"]):
                    matches = selected(doc["spec"]["selector"])
                    self.assertTrue(matches, "the selector matches no pod template")
                    for port in doc["spec"]["ports"]:
                        target = port.get("targetPort")
                        if isinstance(target, str):
                            for containers in matches:
                                names = {p.get("name") for c in containers
                                         for p in c.get("ports", [])}
                                self.assertIn(target, names)
            if doc["kind"] == "PodDisruptionBudget":
                self.assertTrue(selected(doc["spec"]["selector"]["matchLabels"]))

    def test_probes_use_the_health_checker_the_image_installs(self):
        with open(repo_path("deploy", "Dockerfile"), encoding="utf-8") as f:
            dockerfile = f.read()
        self.assertIn("/out/usr/local/bin/smoke-health", dockerfile)
        for path, name, template in pod_specs():
            for container in template["spec"]["containers"]:
                for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
                    if probe in container:
                        command = container[probe]["exec"]["command"]
                        self.assertEqual(command[:2], ["/usr/local/bin/smoke-health", "check"],
                                         f"{path}: {name}/{probe}")


def server_flags_in_deploy():
    """(where, flag) for every smoke-server flag the deployment files pass."""
    found = []

    def scan(where, text):
        for line in text.splitlines():
            if not line.lstrip().startswith("#"):
                found.extend((where, flag) for flag in FLAG.findall(line))

    for path, doc in documents():
        if doc["kind"] == "ConfigMap":
            for key, value in doc.get("data", {}).items():
                scan(f"{path}:{key}", value)
    for path, name, template in pod_specs():
        for container in template["spec"]["containers"]:
            if container["name"] == "smoke-server":
                scan(f"{path}:{name}", " ".join(container.get("args", [])))
    with open(repo_path("deploy", "systemd", "smoke-server.env"), encoding="utf-8") as f:
        scan("deploy/systemd/smoke-server.env", f.read())
    with open(repo_path("deploy", "systemd", "smoke-server.service"), encoding="utf-8") as f:
        unit = f.read()
    exec_start = re.search(r"^ExecStart=(.*?)(?<!\\)$", unit, re.M | re.S)
    scan("deploy/systemd/smoke-server.service:ExecStart", exec_start.group(1))
    with open(repo_path("deploy", "Dockerfile"), encoding="utf-8") as f:
        cmd = re.search(r"^CMD \[(.*?)\]$", f.read(), re.M | re.S)
    scan("deploy/Dockerfile:CMD", cmd.group(1))
    return found


class FlagTest(unittest.TestCase):
    def test_every_server_flag_exists(self):
        help_output = help_text([ARGS.smoke_server, "--helpfull"])
        self.assertIn("--listen", help_output, "smoke-server --helpfull printed no flags")
        known = set(re.findall(r"^\s+--([a-z0-9_]+) ", help_output, re.M))
        used = server_flags_in_deploy()
        self.assertGreater(len(used), 20)
        for where, flag in used:
            with self.subTest(where=where, flag=flag):
                self.assertIn(flag, known, f"{where}: smoke-server has no --{flag}")

    def test_every_health_checker_flag_exists(self):
        checker = repo_path("deploy", "health", "smoke_health.py")
        for path, name, template in pod_specs():
            for container in template["spec"]["containers"]:
                commands = [container.get("command", [])]
                commands += [container[p]["exec"]["command"]
                             for p in ("startupProbe", "readinessProbe", "livenessProbe")
                             if p in container]
                for command in commands:
                    if command[:1] != ["/usr/local/bin/smoke-health"]:
                        continue
                    mode = command[1]
                    known = set(FLAG.findall(help_text([sys.executable, checker, mode, "--help"])))
                    for flag in FLAG.findall(" ".join(command[2:])):
                        self.assertIn(flag, known, f"{path}:{name}: smoke-health {mode} --{flag}")

    def test_the_image_exposes_the_ports_the_flags_listen_on(self):
        with open(repo_path("deploy", "Dockerfile"), encoding="utf-8") as f:
            dockerfile = f.read()
        exposed = set(re.search(r"^EXPOSE (.*)$", dockerfile, re.M).group(1).split())
        cmd = re.search(r"^CMD \[(.*?)\]$", dockerfile, re.M | re.S).group(1)
        self.assertEqual(exposed, {re.search(r"--listen=[^:]+:(\d+)", cmd).group(1),
                                   re.search(r"--metrics_port=(\d+)", cmd).group(1)})


class DockerfileTest(unittest.TestCase):
    def test_every_copied_path_exists(self):
        with open(repo_path("deploy", "Dockerfile"), encoding="utf-8") as f:
            lines = f.read().replace("\\\n", " ").splitlines()
        copies = 0
        for line in lines:
            words = line.split()
            if not words or words[0] != "COPY" or any(w.startswith("--from") for w in words):
                continue
            for source in words[1:-1]:
                copies += 1
                self.assertTrue(glob.glob(repo_path(source)), f"COPY {source}: not in the repo")
        self.assertGreaterEqual(copies, 2)
        # Files the build stage takes from the copied context (/src is the repository).
        for line in lines:
            for source in re.findall(r"/src/(\S+)", line):
                if source.startswith("scripts/install-deps.sh"):
                    continue
                self.assertTrue(glob.glob(repo_path(source)), f"/src/{source}: not in the repo")

    def test_dockerignore_keeps_sources(self):
        with open(repo_path(".dockerignore"), encoding="utf-8") as f:
            ignored = [line.strip() for line in f if line.strip() and not line.startswith("#")]
        for needed in ("scripts", "deploy", "server", "proto", "CMakeLists.txt"):
            self.assertNotIn(needed, ignored)
        self.assertIn("build", ignored)


class SystemdTest(unittest.TestCase):
    def test_unit_verifies(self):
        analyze = shutil.which("systemd-analyze")
        if analyze is None:
            self.skipTest("systemd-analyze is not installed (package systemd)")
        with open(repo_path("deploy", "systemd", "smoke-server.service"), encoding="utf-8") as f:
            unit = f.read()
        self.assertIn("ExecStart=/usr/local/bin/smoke-server", unit)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "smoke-server.service")
            with open(path, "w", encoding="utf-8") as f:
                f.write(unit.replace("/usr/local/bin/smoke-server",
                                     os.path.abspath(ARGS.smoke_server)))
            result = subprocess.run([analyze, "verify", path], capture_output=True, text=True,
                                    timeout=60, check=False)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertEqual(result.stderr.strip(), "", "systemd-analyze warned")

    def test_env_file_sets_the_flags_variable(self):
        with open(repo_path("deploy", "systemd", "smoke-server.env"), encoding="utf-8") as f:
            lines = [line for line in f if line.strip() and not line.startswith("#")]
        self.assertEqual([line.split("=", 1)[0] for line in lines], ["SMOKE_SERVER_FLAGS"])


def main():
    global ARGS
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--repo", required=True, help="repository root")
    parser.add_argument("--smoke_server", required=True, help="the built smoke-server")
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0], "-v"] + rest)


if __name__ == "__main__":
    main()
