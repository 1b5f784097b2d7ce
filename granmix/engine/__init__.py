"""Engine adapters: how to run a deck, where its outputs are, how to read its errors."""
