"""The domain language: s-expressions with positions, the Domain model, traces."""
