"""Python packaging for fsa_evolve: read by pip (the venv) and by catkin_python_setup()."""

import re
from pathlib import Path

from setuptools import find_packages, setup

VERSION = re.search(r"<version>([^<]+)</version>", Path(__file__).with_name("package.xml").read_text()).group(1)

setup(
    name="fsa_evolve",
    version=VERSION,
    packages=find_packages("src"),  # every package under src/, so a new one is never left out
    package_dir={"": "src"},
    package_data={"fsa_evolve": ["data/*.npz", "web/*", *(f"data/new_task/{'*/' * d}*.tmpl" for d in range(3))]},
    python_requires=">=3.11",
    entry_points={"console_scripts": ["fsa-evolve = fsa_evolve.cli:main"]},
)
