"""Physical scale from the depth frame (KDE peak of SfM depth / sensor depth) and actual-size models."""
