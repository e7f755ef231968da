"""Writes small TorchScript image models for the describe tests (Debian's python3-torch).

Usage: make_image_model.py OUT_DIR
  OUT_DIR/cnn.pt      [B, 3, H, W] -> [B, 16]: conv 3x3, ReLU, conv 3x3, global average pool, linear
  OUT_DIR/cnn4d.pt    the same descriptors as [B, 16, 1, 1] (a pooled feature map, as many backbones give)
  OUT_DIR/bad.pt      [B, 16, 2]: not a descriptor shape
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


def main() -> None:
    out = sys.argv[1]
    torch.manual_seed(7)
    cnn = SmallCnn(False).eval()
    torch.jit.script(cnn).save(f"{out}/cnn.pt")
    cnn4d = SmallCnn(True).eval()
    cnn4d.load_state_dict(cnn.state_dict())
    torch.jit.script(cnn4d).save(f"{out}/cnn4d.pt")
    torch.jit.script(Bad()).save(f"{out}/bad.pt")


if __name__ == "__main__":
    main()
