

#: the public modules
__all__ = ["config_text", "folder", "survey"]
