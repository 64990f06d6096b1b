"""Built-in surrogates: the paper's published network and our ONNX-served rocknet."""
