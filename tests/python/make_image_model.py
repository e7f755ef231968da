"""Writes small TorchScript image models for the describe tests (Debian's python3-torch).

Usage: make_image_model.py OUT_DIR
  OUT_DIR/cnn.pt      [B, 3, H, W] -> [B, 16]: conv 3x3, ReLU, conv 3x3, global average pool, linear
  OUT_DIR/cnn4d.pt    the same descriptors as [B, 16, 1, 1] (a pooled feature map, as many backbones give)
  OUT_DIR/bad.pt      [B, 16, 2]: not a descriptor shape
  OUT_DIR/cnn4.pt     a four-layer CNN (3x3 convolutions of 32, 64, 128, 128 channels, max-pool after
                      the first three, flattened): the small image model of docs/images.md's timings
  OUT_DIR/bn.pt       a backbone to fine-tune (model.kind image_model): conv 3x3 (conv1), batch norm
                      (bn1), ReLU, conv 3x3 stride 2 (layer2.0), ReLU, global average pool -> [B, 16]
  OUT_DIR/view.pt     conv 3x3 (4 channels), ReLU, 2x2 max-pool, flattened with .view(B, -1): a model
                      that refuses channels-last input (its strides do not allow the view)
"""
import sys

import torch


class SmallCnn(torch.nn.Module):
    def __init__(self, keep_map: bool):
        super().__init__()
        self.conv1 = torch.nn.Conv2d(3, 8, 3, padding=1)
        self.conv2 = torch.nn.Conv2d(8, 16, 3, padding=1, stride=2)
        self.head = torch.nn.Linear(16, 16)
        self.keep_map = keep_map

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = torch.relu(self.conv2(torch.relu(self.conv1(x))))
        d = self.head(y.mean(dim=(2, 3)))
        if self.keep_map:
            return d[:, :, None, None]
        return d


class Bad(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x.mean(dim=(2, 3))[:, :1].repeat(1, 32).view(x.shape[0], 16, 2)


class FourLayerCnn(torch.nn.Module):
    def __init__(self):
        super().__init__()
        layers = []
        channels = [3, 32, 64, 128, 128]
        for i in range(4):
            layers += [torch.nn.Conv2d(channels[i], channels[i + 1], 3, padding=1), torch.nn.ReLU()]
            if i < 3:
                layers.append(torch.nn.MaxPool2d(2))
        self.features = torch.nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.nn.functional.normalize(self.features(x).flatten(1), dim=1)


class BatchNormBackbone(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.conv1 = torch.nn.Conv2d(3, 8, 3, padding=1)
        self.bn1 = torch.nn.BatchNorm2d(8)
        self.layer2 = torch.nn.Sequential(torch.nn.Conv2d(8, 16, 3, padding=1, stride=2))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = torch.relu(self.layer2(torch.relu(self.bn1(self.conv1(x)))))
        return y.mean(dim=(2, 3))


class ViewFlatten(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.conv = torch.nn.Conv2d(3, 4, 3, padding=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = torch.max_pool2d(torch.relu(self.conv(x)), 2)
        return y.view(y.size(0), -1)


def main() -> None:
    out = sys.argv[1]
    torch.manual_seed(7)
    cnn = SmallCnn(False).eval()
    torch.jit.script(cnn).save(f"{out}/cnn.pt")
    cnn4d = SmallCnn(True).eval()
    cnn4d.load_state_dict(cnn.state_dict())
    torch.jit.script(cnn4d).save(f"{out}/cnn4d.pt")
    torch.jit.script(Bad()).save(f"{out}/bad.pt")
    torch.jit.script(FourLayerCnn().eval()).save(f"{out}/cnn4.pt")
    torch.jit.script(BatchNormBackbone().eval()).save(f"{out}/bn.pt")
    torch.jit.script(ViewFlatten().eval()).save(f"{out}/view.pt")


if __name__ == "__main__":
    main()
