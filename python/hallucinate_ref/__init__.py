"""PyTorch reference of the Hallucinating Robots autoencoder: the oracle the C++ library is checked against."""
from .model import AutoEncoder, SPECS, make_model
from .safetensors_io import save_file, load_file
from . import heads
