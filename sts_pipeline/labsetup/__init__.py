"""From a folder of a lab's recordings to a workflow config (``sts init``, issue 28)."""

#: the public modules
__all__ = ["config_text", "folder", "survey"]
