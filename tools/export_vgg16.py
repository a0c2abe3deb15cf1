#!/usr/bin/env python3
"""Exports torchvision's ImageNet VGG-16 convolutions for pidloc's VGG-16 encoder.

Run once, outside the project, where torch and torchvision are installed and can download the
weights (pidloc itself never downloads anything):

    pip install torch torchvision
    python3 tools/export_vgg16.py vgg16_imagenet.pt

then name the file in a training configuration (configs/pidloc_paper.yaml):

    network:
      encoder: vgg16
      pretrained: vgg16_imagenet.pt

The file is a TorchScript module whose buffers are torchvision's vgg16().features tensors, the
dots of their names replaced by underscores (features_0_weight, features_0_bias, ...,
features_28_bias): the names and shapes frontend/pidloc/internal/unet.cpp reads, with an error
naming the key for any that is missing or of another shape. Only the first training run reads
it; its checkpoints carry the weights from then on.
"""
import argparse

import torch
import torchvision


class VggFeatures(torch.nn.Module):
    """The convolution tensors of vgg16().features as named buffers."""

    def __init__(self, features: torch.nn.Module):
        super().__init__()
        for name, tensor in features.state_dict().items():
            self.register_buffer("features_" + name.replace(".", "_"), tensor.detach().clone())

    def forward(self) -> torch.Tensor:  # TorchScript wants a method; pidloc reads the buffers
        return self.features_0_weight


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="file to write, e.g. vgg16_imagenet.pt")
    args = parser.parse_args()
    vgg = torchvision.models.vgg16(weights=torchvision.models.VGG16_Weights.IMAGENET1K_V1)
    module = torch.jit.script(VggFeatures(vgg.features))
    module.save(args.out)
    convs = [k for k in vgg.features.state_dict() if k.endswith("weight")]
    print(f"{args.out}: {len(convs)} convolutions of torchvision's ImageNet VGG-16")


if __name__ == "__main__":
    main()
