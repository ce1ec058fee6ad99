"""Common base of the YAML models: frozen, unknown keys rejected; text types without control
characters (``uuvgen.config.limits``)."""

from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict

from uuvgen.config.limits import check_name, check_text


class Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Name = Annotated[str, AfterValidator(check_name)]   # a name: no control character at all
Text = Annotated[str, AfterValidator(check_text)]   # free text: tab and newlines allowed
