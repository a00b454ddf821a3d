"""ttbot: a robot table tennis player (C++ realtime core + Python learning jobs)."""

# In a development tree the compiled extension and the generated messages live in
# build*/py/ttbot; extend_path lets them join this package when that folder is on sys.path.
__path__ = __import__("pkgutil").extend_path(__path__, __name__)

__version__ = "0.1.0"
