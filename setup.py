"""Build hook (everything else is in pyproject.toml): stamp the commit of the bipedcli
source being built into the package as ``bipedcli/_build_info.py``, for wheels and
sdists. Only a git work tree whose top is this folder counts; an sdist carries the
stamp of the checkout it was made from."""

import importlib.util
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("_bipedcli_build_info", HERE / "bipedcli" / "infra" / "build_info.py")
_rule = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_rule)  # the package's own rule, loaded without importing the package
checkout_commit = _rule.checkout_commit

STAMP = "_build_info.py"


def commit() -> str | None:
    found = checkout_commit(HERE)
    if found:
        return found
    stamp = HERE / "bipedcli" / STAMP  # building from an sdist
    if stamp.is_file():
        scope: dict = {}
        exec(stamp.read_text(), scope)
        return scope.get("COMMIT")
    return None


def write_stamp(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / STAMP).write_text(f'"""Written at build time by setup.py."""\nCOMMIT = {commit()!r}\n')


class BuildPy(build_py):
    def run(self):
        super().run()
        if not self.editable_mode:  # an editable install asks git at run time
            write_stamp(Path(self.build_lib) / "bipedcli")


class SDist(sdist):
    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        write_stamp(Path(base_dir) / "bipedcli")


setup(cmdclass={"build_py": BuildPy, "sdist": SDist})
