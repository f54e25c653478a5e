"""Navigation algorithms: algorithm files, their observations, and the product with the free LTS."""
