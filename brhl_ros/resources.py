"""Where the package's installed files are: share/brhl_ros (urdf/, config/) and the data tables."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

PACKAGE = "brhl_ros"


def share_dir() -> Path:
    """The package's share directory (``<prefix>/share/brhl_ros``), via the ament index.

    When brhl_ros is imported from a source checkout (package.xml beside the package, as in an
    editable install or a test run from the repository), the checkout itself is the share directory,
    so urdf/ and config/ are always those of the code that runs.
    """
    checkout = Path(__file__).resolve().parent.parent
    if (checkout / "package.xml").is_file() and (checkout / "setup.py").is_file():
        return checkout
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

        try:
            return Path(get_package_share_directory(PACKAGE))
        except PackageNotFoundError:
            pass
    except ImportError:  # no ament_index_python: a pure-model use of the package
        pass
    return checkout


def share_file(*parts: str) -> Path:
    """A file under the share directory, e.g. ``share_file("urdf", "brhl_leg.urdf")``."""
    return share_dir().joinpath(*parts)


def data_file(name: str) -> Path:
    """A reference-data table shipped inside the package (``brhl_ros/data/<name>``)."""
    return Path(str(resources.files(PACKAGE).joinpath("data", name)))
