"""PyTorch reference of the Hallucinating Robots autoencoder: the oracle the C++ library is checked against."""
from .model import AutoEncoder, SPECS, make_model, model_from_metadata
from .safetensors_io import save_file, load_file
from . import heads
