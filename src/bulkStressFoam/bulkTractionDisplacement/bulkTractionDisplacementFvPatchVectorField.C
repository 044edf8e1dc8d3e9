/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "bulkTractionDisplacementFvPatchVectorField.H"
#include "addToRunTimeSelectionTable.H"
#include "volFields.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::bulkTractionDisplacementFvPatchVectorField::
bulkTractionDisplacementFvPatchVectorField
(
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF
)
:
    fixedGradientFvPatchVectorField(p, iF),
    traction_(p.size(), Zero),
    pressure_(p.size(), Zero),
    sigmaName_("sigma"),
    KName_("impK"),
    curTimeIndex_(-1)
{
    fvPatchVectorField::operator=(patchInternalField());
    gradient() = Zero;
}


Foam::bulkTractionDisplacementFvPatchVectorField::
bulkTractionDisplacementFvPatchVectorField
(
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF,
    const dictionary& dict
)
:
    fixedGradientFvPatchVectorField(p, iF),
    traction_(p.size(), Zero),
    pressure_(p.size(), Zero),
    sigmaName_(dict.getOrDefault<word>("sigmaName", "sigma")),
    KName_(dict.getOrDefault<word>("KName", "impK")),
    curTimeIndex_(-1)
{
    if (dict.found("traction"))
    {
        traction_ = vectorField("traction", dict, p.size());
    }
    if (dict.found("pressure"))
    {
        pressure_ = scalarField("pressure", dict, p.size());
    }
    if (dict.found("gradient"))
    {
        gradient() = vectorField("gradient", dict, p.size());
    }
    else
    {
        gradient() = Zero;
    }
    if (dict.found("value"))
    {
        fvPatchVectorField::operator=(vectorField("value", dict, p.size()));
    }
    else
    {
        fvPatchVectorField::operator=(patchInternalField());
    }
}


Foam::bulkTractionDisplacementFvPatchVectorField::
bulkTractionDisplacementFvPatchVectorField
(
    const bulkTractionDisplacementFvPatchVectorField& ptf,
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF,
    const fvPatchFieldMapper& mapper
)
:
    fixedGradientFvPatchVectorField(ptf, p, iF, mapper),
    traction_(mapper(ptf.traction_)),
    pressure_(mapper(ptf.pressure_)),
    sigmaName_(ptf.sigmaName_),
    KName_(ptf.KName_),
    curTimeIndex_(-1)
{}


Foam::bulkTractionDisplacementFvPatchVectorField::
bulkTractionDisplacementFvPatchVectorField
(
    const bulkTractionDisplacementFvPatchVectorField& ptf
)
:
    fixedGradientFvPatchVectorField(ptf),
    traction_(ptf.traction_),
    pressure_(ptf.pressure_),
    sigmaName_(ptf.sigmaName_),
    KName_(ptf.KName_),
    curTimeIndex_(-1)
{}


Foam::bulkTractionDisplacementFvPatchVectorField::
bulkTractionDisplacementFvPatchVectorField
(
    const bulkTractionDisplacementFvPatchVectorField& ptf,
    const DimensionedField<vector, volMesh>& iF
)
:
    fixedGradientFvPatchVectorField(ptf, iF),
    traction_(ptf.traction_),
    pressure_(ptf.pressure_),
    sigmaName_(ptf.sigmaName_),
    KName_(ptf.KName_),
    curTimeIndex_(-1)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::bulkTractionDisplacementFvPatchVectorField::autoMap
(
    const fvPatchFieldMapper& m
)
{
    fixedGradientFvPatchVectorField::autoMap(m);
    traction_.autoMap(m);
    pressure_.autoMap(m);
}


void Foam::bulkTractionDisplacementFvPatchVectorField::rmap
(
    const fvPatchVectorField& ptf,
    const labelList& addr
)
{
    fixedGradientFvPatchVectorField::rmap(ptf, addr);
    const auto& tptf =
        refCast<const bulkTractionDisplacementFvPatchVectorField>(ptf);
    traction_.rmap(tptf.traction_, addr);
    pressure_.rmap(tptf.pressure_, addr);
}


void Foam::bulkTractionDisplacementFvPatchVectorField::updateCoeffs()
{
    if (updated())
    {
        return;
    }
    if (curTimeIndex_ == db().time().timeIndex())
    {
        // Updated in this iteration already: keep the coefficients
        fixedGradientFvPatchVectorField::updateCoeffs();
        return;
    }
    curTimeIndex_ = db().time().timeIndex();

    const label patchi = patch().index();
    const vectorField n(patch().nf());

    if
    (
        db().foundObject<volScalarField>(KName_)
     && db().foundObject<volSymmTensorField>(sigmaName_)
    )
    {
        const scalarField& K =
            db().lookupObject<volScalarField>(KName_).boundaryField()[patchi];
        const symmTensorField& sigma =
            db().lookupObject<volSymmTensorField>(sigmaName_)
           .boundaryField()[patchi];

        // The traction's mismatch over the implicit stiffness
        gradient() += (traction_ - pressure_*n - (n & sigma))/K;
    }

    fixedGradientFvPatchVectorField::updateCoeffs();
}


void Foam::bulkTractionDisplacementFvPatchVectorField::write(Ostream& os) const
{
    fixedGradientFvPatchVectorField::write(os);
    traction_.writeEntry("traction", os);
    pressure_.writeEntry("pressure", os);
    os.writeEntryIfDifferent<word>("sigmaName", "sigma", sigmaName_);
    os.writeEntryIfDifferent<word>("KName", "impK", KName_);
    writeEntry("value", os);
}


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
    makePatchTypeField
    (
        fvPatchVectorField,
        bulkTractionDisplacementFvPatchVectorField
    );
}

// ************************************************************************* //
