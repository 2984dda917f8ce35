"""ITTC irregular long-crested sea and wave loads on the simplified NPS AUV II hull; wave node."""
