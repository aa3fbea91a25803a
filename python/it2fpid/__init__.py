"""it2fpid."""
