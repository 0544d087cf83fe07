"""Everything that reads ground truth or manual measurements: the processing stages never import it."""
