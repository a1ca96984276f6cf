"""The package's licence is stated once and consistently, and shipped with it.

ament_copyright (the ROS python package template's ``test_copyright.py``) checks a copyright
and licence header in every source file; the template itself skips that test until the files
have headers, and these have none: the licence is stated for the whole package instead.
Checked here: LICENSE is the Apache License 2.0 text, package.xml and setup.py name
Apache-2.0, the install space gets LICENSE beside package.xml (setup.py data_files), and no
source file states another licence (a ``# SPDX-License-Identifier:`` line other than Apache-2.0).
"""
import ast
import re
import xml.etree.ElementTree as ET

import pytest

from conftest import ROOT

LICENSE_ID = "Apache-2.0"
SOURCE_DIRS = ("hdd_sim_ros", "launch", "test", "bench", "examples", "tools")


@pytest.mark.linter
def test_license_file_is_the_apache_2_text():
    text = (ROOT / "LICENSE").read_text()
    assert "Apache License" in text and "Version 2.0, January 2004" in text and "END OF TERMS AND CONDITIONS" in text


@pytest.mark.linter
def test_package_xml_and_setup_py_name_the_same_license():
    assert ET.parse(ROOT / "package.xml").getroot().findtext("license") == LICENSE_ID
    calls = [n for n in ast.walk(ast.parse((ROOT / "setup.py").read_text())) if isinstance(n, ast.Call)
             and getattr(n.func, "id", "") == "setup"]
    license_kw = {k.arg: k.value for k in calls[0].keywords}["license"]
    assert isinstance(license_kw, ast.Constant) and license_kw.value == LICENSE_ID


@pytest.mark.linter
def test_license_is_installed_with_the_package():
    text = (ROOT / "setup.py").read_text()
    assert re.search(r"""\(f"share/\{PACKAGE\}", \[[^]]*"LICENSE"[^]]*\]\)""", text), \
        "setup.py data_files must install LICENSE into share/hdd_sim_ros"


@pytest.mark.linter
def test_no_source_file_states_another_license():
    others = []
    for folder in SOURCE_DIRS:
        for path in (ROOT / folder).rglob("*.py"):
            for match in re.finditer(r"^#\s*SPDX-License-Identifier:\s*(\S+)", path.read_text(encoding="utf-8"), re.M):
                if match.group(1) != LICENSE_ID:
                    others.append(f"{path.relative_to(ROOT)}: {match.group(1)}")
    assert not others, others
