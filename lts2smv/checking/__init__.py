"""Running the model checkers (NuSMV, Storm) and replaying their traces."""
